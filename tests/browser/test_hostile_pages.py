"""Issue 24 in a real browser: another site's page cannot write to the local service (M6),
and /docs works under its Content-Security-Policy (L5)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from conftest import CHROMIUM, CHROMIUM_ARGS

NAV = "navigation-deterministic"
ATTACKER = "http://attacker.example"


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Chromium without its Private Network Access checks, which would stop a public page's
    requests to 127.0.0.1 before they are sent: other browsers have none, and the service
    must refuse them itself."""
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM}: apt-get install chromium (see .ci/run)")
    from playwright.sync_api import sync_playwright

    off = ("BlockInsecurePrivateNetworkRequests,PrivateNetworkAccessSendPreflights,"
           "PrivateNetworkAccessRespectPreflightResults,LocalNetworkAccessChecks")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM,
                              args=[*CHROMIUM_ARGS, f"--disable-features={off}"])
        yield b
        b.close()


def test_another_sites_page_cannot_upload_or_register(served: Any, page: Any) -> None:
    """The page sends what needs no CORS preflight: a multipart upload and a form-encoded
    POST (mode no-cors); the browser adds its Origin, and the service refuses both."""
    target = served.url
    html = f"""<!doctype html><title>x</title><script>
    const form = new FormData();
    form.append("architecture", "onnx");
    form.append("aliases", "production");
    form.append("model", new Blob([new Uint8Array(64)]), "m.onnx");
    window.done = Promise.all([
      fetch("{target}/v1/agents/{NAV}/versions/network",
            {{method: "POST", mode: "no-cors", body: form}}),
      fetch("{target}/v1/agents", {{method: "POST", mode: "no-cors",
            headers: {{"Content-Type": "text/plain"}}, body: '{{"name": "planted"}}'}}),
    ]).then(() => "sent", e => "failed: " + e);
    </script>"""
    page.route(f"{ATTACKER}/**", lambda route: route.fulfill(
        status=200, content_type="text/html", body=html))
    page.goto(f"{ATTACKER}/")
    # "sent", or "Failed to fetch" where the service closed the connection on its 403 while
    # the upload was still arriving: either way the page learns nothing.
    page.evaluate("window.done")
    with httpx.Client(base_url=target, timeout=10) as c:
        assert c.get(f"/v1/agents/{NAV}/versions").json()["count"] == 1
        assert c.get("/v1/agents/planted").status_code == 404
    log = served.server.output()
    # They did reach the service, and were refused there.
    assert f'"POST /v1/agents/{NAV}/versions/network" 403' in log, log[-3000:]
    assert '"POST /v1/agents" 403' in log


def test_the_services_own_pages_still_write(served: Any, page: Any) -> None:
    """A same-origin POST from the service's page (the browser sends Origin with it)."""
    page.goto(f"{served.url}/agents/{NAV}")
    status = page.evaluate("""async () => (await fetch("/v1/ratings", {method: "POST",
        headers: {"Content-Type": "application/json"}, body: JSON.stringify({
          agent: "navigation-deterministic", version: 1, state: "room 0",
          chosen_action: "right", style: "probability", method: "introspection",
          explanation: "I chose to move to the right.", rating: 4})})).status""")
    assert status == 201


def test_the_docs_render_under_their_policy(served: Any, page: Any) -> None:
    blocked: list[str] = []
    page.on("console", lambda m: blocked.append(m.text)
            if "Content Security Policy" in m.text else None)
    response = page.goto(f"{served.url}/docs")
    assert "script-src 'self' 'sha256-" in response.headers["content-security-policy"]
    page.wait_for_selector(".opblock-summary", timeout=20000)  # Swagger UI built the list
    assert page.locator(".opblock-summary").count() > 10
    assert not blocked, blocked
