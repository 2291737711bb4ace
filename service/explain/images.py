"""Camera images sent to /explain: base64 PNGs decoded into observations."""

from __future__ import annotations

import base64
import binascii
import io
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors


def decode_png(text: str, shape: list[int], field: Any) -> NDArray[np.uint8]:
    """A base64 PNG (optionally a data: URL) as an (H, W[, C]) uint8 array of `shape`."""
    from PIL import Image, UnidentifiedImageError

    if text.startswith("data:"):
        text = text.partition(",")[2]
    try:
        raw = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError) as e:
        raise errors.BadShape(field, "expected an array or a base64-encoded PNG image") from e
    try:
        img = Image.open(io.BytesIO(raw))
        if img.format != "PNG":
            raise errors.BadShape(field, f"expected a PNG image, got {img.format}")
        h, w = shape[0], shape[1] if len(shape) > 1 else 1
        if img.size != (w, h):
            raise errors.BadShape(field, f"image is {img.size[0]}x{img.size[1]}; expected "
                                         f"{w}x{h} (shape {shape})")
        channels = shape[2] if len(shape) == 3 else 1
        mode = {1: "L", 3: "RGB", 4: "RGBA"}.get(channels)
        if mode is None:
            raise errors.BadShape(field, f"images need 1, 3 or 4 channels, not shape {shape}")
        has = _channels(img)
        if has != channels:
            raise errors.BadShape(field, f"image has {has} channel{'s' * (has != 1)} (PNG mode "
                                         f"{img.mode}); the agent's observations have "
                                         f"{channels} (shape {shape}): send the camera's own "
                                         f"image, not a converted one")
        arr = np.asarray(img.convert(mode), dtype=np.uint8)
    except (UnidentifiedImageError, OSError, Image.DecompressionBombError) as e:
        raise errors.BadShape(field, f"not a readable PNG image: {e}") from e
    return arr.reshape(shape)


def _channels(img: Any) -> int:
    """The channels a PNG holds: a palette image counts as RGB (RGBA with transparency)."""
    if img.mode == "P":
        return 4 if "transparency" in img.info else 3
    return len(img.getbands())
