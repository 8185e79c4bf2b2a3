"""Study entry points, each ``python -m studies.<name>``: thin command-line layers over the library.

Every study has ``--help`` and ``--out DIR`` (default ``results/<study>/``) and writes ``summary.json``, CSV
tables and PNG figures atomically; exit status 0 on success, 2 on bad input, 1 on an internal failure.
"""
