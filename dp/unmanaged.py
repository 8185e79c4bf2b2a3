"""``unmanaged(a)``: a view of array ``a`` that numba does not reference-count, for scratch buffers handed to a
function once per state in a hot loop.

numba increfs and decrefs every array argument of a function it does not inline: an atomic operation each. The
kernels hand the transition its two scratch buffers once per state (four increfs and four decrefs: a tenth of a
serial solve's time). The view's meminfo is null, so those operations return at once. The caller keeps the
buffer alive for as long as the view is used (the view does not own it).
"""

import numba as nb
from numba.core import cgutils


@nb.extending.intrinsic
def unmanaged(typingctx, arr):
    """The array ``arr`` with a null meminfo (not reference-counted; it does not keep the buffer alive)."""
    if not isinstance(arr, nb.types.Array):
        return None

    def codegen(context, builder, signature, args):
        view = cgutils.create_struct_proxy(signature.return_type)(context, builder, value=args[0])
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        return view._getvalue()
    return arr(arr), codegen
