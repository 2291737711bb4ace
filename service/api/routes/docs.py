"""The Swagger UI, served from the package (so it works offline), and the OpenAPI document;
both need a key when reading does (XRL_READ_REQUIRES_KEY)."""

from __future__ import annotations

import base64
import hashlib
import re

from fastapi import APIRouter, Request
from fastapi.openapi.docs import get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import HTMLResponse, JSONResponse

from service.api.deps import KeyFirstRoute, ReadAnyAuth

OPENAPI_URL = "/openapi.json"
router = APIRouter(include_in_schema=False, route_class=KeyFirstRoute, dependencies=[ReadAnyAuth])


@router.get(OPENAPI_URL)
async def openapi(request: Request) -> JSONResponse:
    return JSONResponse(request.app.openapi())


def with_policy(page: HTMLResponse) -> HTMLResponse:
    """`page` with a Content-Security-Policy that lets it run only its own scripts: the
    bundle from /static and its inline ones, by their hashes (no `unsafe-inline`), and be
    framed by no one. Swagger UI sets inline styles and shows data: images."""
    inline = re.findall(rb"<script>(.*?)</script>", bytes(page.body), flags=re.S)
    hashes = " ".join("'sha256-" + base64.b64encode(hashlib.sha256(s).digest()).decode() + "'"
                      for s in inline)
    page.headers["content-security-policy"] = (
        f"default-src 'none'; script-src 'self' {hashes}; style-src 'self' 'unsafe-inline'; "
        "img-src 'self' data:; connect-src 'self'; base-uri 'none'; form-action 'self'; "
        "frame-ancestors 'none'")
    return page


@router.get("/docs")
async def docs() -> HTMLResponse:
    return with_policy(get_swagger_ui_html(
        openapi_url=OPENAPI_URL, title="xrl-explain API",
        swagger_js_url="/static/swagger-ui/swagger-ui-bundle.js",
        swagger_css_url="/static/swagger-ui/swagger-ui.css",
        swagger_favicon_url="/static/swagger-ui/favicon-32x32.png",
        oauth2_redirect_url="/docs/oauth2-redirect",
    ))


@router.get("/docs/oauth2-redirect")
async def oauth2_redirect() -> HTMLResponse:
    return with_policy(get_swagger_ui_oauth2_redirect_html())
