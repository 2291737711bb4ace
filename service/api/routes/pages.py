"""Pages for people: HTML shells whose scripts ask the API (same origin) for everything.

A shell holds no data, so it is served to anyone; what it shows comes from the API, which
applies the service's keys (a page asks for the key when the API answers 401). The scripts
build the page from text nodes only, and the Content-Security-Policy runs no script but the
service's own files, so nothing a client stored (an agent's phrases, a participant id) can
become markup or code.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

from service.api.deps import AgentPath, StudyPath

PAGES = Path(__file__).resolve().parents[2] / "static" / "pages"
HEADERS = {
    "Content-Security-Policy": "default-src 'self'; script-src 'self'; style-src 'self'; "
                               "img-src 'self' data:; connect-src 'self'; object-src 'none'; "
                               "base-uri 'none'; form-action 'self'; frame-ancestors 'none'",
    "Referrer-Policy": "same-origin",
}
"""Beside the headers every answer carries (service.runtime.middleware.ALWAYS: nosniff)."""

router = APIRouter(include_in_schema=False)


@lru_cache
def _page(name: str) -> bytes:
    return (PAGES / name).read_bytes()


def page(name: str) -> HTMLResponse:
    return HTMLResponse(_page(name), headers=HEADERS)


@router.get("/")
async def home_page() -> HTMLResponse:
    """The agents, with their goals, versions and aliases."""
    return page("index.html")


@router.get("/agents/{name}")
async def agent_page(name: AgentPath) -> HTMLResponse:
    """An agent's explanation panel."""
    return page("agent.html")


@router.get("/agents/{name}/live")
async def live_page(name: AgentPath) -> HTMLResponse:
    """The latest explanation a robot asked for about the agent, as it changes."""
    return page("live.html")


@router.get("/study/{study}")
async def study_page(study: StudyPath) -> HTMLResponse:
    """A usefulness study: participants rate explanations; `?owner` shows the results."""
    return page("study.html")
