"""``.npz`` archives whose bytes depend only on the arrays (dataset items hash and compare).

``numpy.savez`` stamps the current time into each zip member; :func:`npz_bytes` writes fixed
timestamps, deflate level 6, members in the mapping's order, never a pickle. Read the result back
with ``np.load(..., allow_pickle=False)``.
"""

from __future__ import annotations

import io
import zipfile
from typing import Mapping

import numpy as np


def npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """The ``.npz`` archive of ``arrays`` (name -> array, at least 1-d or 0-d, any dtype but
    object) as bytes: entries in the given order, each ``NAME.npy``."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=6) as zf:
        for key, value in arrays.items():
            arr = np.asarray(value)
            arr = arr if arr.flags.c_contiguous else arr.copy()
            member = io.BytesIO()
            np.lib.format.write_array(member, arr, allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, member.getvalue())
    return buf.getvalue()
