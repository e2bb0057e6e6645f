"""Reading and writing recordings and results: UFF 58/55/164 (pyuff), TDMS (npTDMS), CSV and NPZ.

Reading UFF, writing modes as UFF and TDMS either way need the optional extra ``pip install gearoma[io]``
(:func:`write_uff` writes dataset 58 itself). Readers return a complete object or raise;
writers write to a temporary file beside the target and rename it, so a failure never leaves a partial file.
"""

from .tabular import read_csv, read_npz, read_tdms, write_csv, write_npz, write_tdms
from .uff import read_uff, write_modes_uff, write_uff

__all__ = [
    "read_csv",
    "read_npz",
    "read_tdms",
    "read_uff",
    "write_csv",
    "write_modes_uff",
    "write_npz",
    "write_tdms",
    "write_uff",
]
