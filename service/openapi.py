"""Exporting the OpenAPI document that the client SDK under openapi/ is generated from."""

from __future__ import annotations

import json
from pathlib import Path


def openapi_text() -> str:
    from service.app import openapi_document

    return json.dumps(openapi_document(), indent=2, ensure_ascii=False) + "\n"


def write_openapi(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(openapi_text())
