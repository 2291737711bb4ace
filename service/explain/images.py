"""Camera images sent to /explain: base64 PNGs decoded into observations."""

from __future__ import annotations

import base64
import binascii
import io
import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors

NOT_A_PNG = "not a readable PNG image"


def base64_text(text: str) -> str:
    """The base64 of a base64 PNG or of a data: URL."""
    return text.partition(",")[2] if text.startswith("data:") else text


def png_bytes(text: str, field: Any) -> bytes:
    """The file of a base64 PNG (optionally a data: URL), or a BadShape naming `field`."""
    try:
        return base64.b64decode(base64_text(text), validate=True)
    except (binascii.Error, ValueError) as e:
        raise errors.BadShape(field, "expected an array or a base64-encoded PNG image") from e


def decode_png(text: str, shape: list[int], field: Any) -> NDArray[np.uint8]:
    """A base64 PNG (optionally a data: URL) as an (H, W[, C]) uint8 array of `shape`."""
    return png_array(png_bytes(text, field), shape, field)


def png_array(raw: bytes, shape: list[int], field: Any) -> NDArray[np.uint8]:
    """A PNG file as an (H, W[, C]) uint8 array of `shape`.

    Whatever the bytes are, the answer is the array or a BadShape naming `field`, in our
    words: PIL's messages name its internals (and heap addresses), and a malformed chunk
    can make it raise nearly anything.
    """
    from PIL import Image

    h, w = shape[0], shape[1] if len(shape) > 1 else 1
    channels = shape[2] if len(shape) == 3 else 1
    mode = {1: "L", 3: "RGB", 4: "RGBA"}.get(channels)
    if mode is None:
        raise errors.BadShape(field, f"images need 1, 3 or 4 channels, not shape {shape}")
    problem = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            img = Image.open(io.BytesIO(raw), formats=["PNG"])
            has = _channels(img)
            if img.size != (w, h):
                problem = (f"image is {img.size[0]}x{img.size[1]}; expected {w}x{h} "
                           f"(shape {shape})")
            elif has != channels:
                problem = (f"image has {has} channel{'s' * (has != 1)} (PNG mode {img.mode}); "
                           f"the agent's observations have {channels} (shape {shape}): send "
                           "the camera's own image, not a converted one")
            else:
                arr = np.asarray(img.convert(mode), dtype=np.uint8)
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as e:
        raise errors.BadShape(field, "the image is far larger decoded than its size says "
                                     "(a decompression bomb)") from e
    except Exception as e:  # noqa: BLE001 - bad chunks raise ValueError, SyntaxError, ...
        raise errors.BadShape(field, f"{NOT_A_PNG}: {_reason(e)}") from e
    if problem is not None:
        raise errors.BadShape(field, problem)
    return arr.reshape(shape)


def _reason(e: Exception) -> str:
    """What was wrong with the image, in a few words of ours."""
    from PIL import UnidentifiedImageError

    if isinstance(e, UnidentifiedImageError):
        return "the bytes are not a PNG file"
    if isinstance(e, EOFError | OSError) and "truncated" in str(e).lower():
        return "the file is truncated"
    return "a chunk of the file is malformed or too large"


def _channels(img: Any) -> int:
    """The channels a PNG holds: a palette image counts as RGB (RGBA with transparency)."""
    if img.mode == "P":
        return 4 if "transparency" in img.info else 3
    return len(img.getbands())
