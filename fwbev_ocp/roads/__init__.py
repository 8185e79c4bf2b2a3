"""Road-usage analysis on real GPS trips (thesis chapter 4.2): import, cleaning, grade, per-trip energy figures."""
