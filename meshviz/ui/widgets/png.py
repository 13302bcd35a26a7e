"""Images as arrays and PNG files: a QImage → (h, w, 3) uint8, and an array → PNG written atomically."""

from __future__ import annotations

import numpy as np
from qtpy import QtGui

from meshviz.core.io.atomic import atomic_path


def qimage_array(qimg: QtGui.QImage) -> np.ndarray:
    """(h, w, 3) uint8 copy of a QImage."""
    qimg = qimg.convertToFormat(QtGui.QImage.Format_RGB888)
    w, h, bpl = qimg.width(), qimg.height(), qimg.bytesPerLine()
    buf = np.frombuffer(qimg.constBits(), np.uint8, count=bpl * h).reshape(h, bpl)
    return buf[:, : 3 * w].reshape(h, w, 3).copy()


def write_png(path, img: np.ndarray) -> None:
    """Write an (h, w, 3) uint8 image as PNG (atomically)."""
    img = np.ascontiguousarray(img[..., :3], dtype=np.uint8)
    h, w = img.shape[:2]
    qimg = QtGui.QImage(img.data, w, h, 3 * w, QtGui.QImage.Format_RGB888)
    with atomic_path(path) as tmp:
        if not qimg.save(str(tmp), "PNG"):
            raise OSError("could not write PNG")
