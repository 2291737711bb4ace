"""Every router of the API, in the order their routes are matched: /explain first, since
robots call it after every action and a request is matched against the routes in order."""

from fastapi.routing import APIRoute

from service.api.routes import (
    agents,
    aliases,
    calibration,
    docs,
    episodes,
    explain,
    health,
    live,
    pages,
    ratings,
    studies,
    tables,
    versions,
)

ROUTERS = [m.router for m in (explain, agents, versions, tables, aliases, episodes, calibration,
                              health, docs, live, studies, ratings, pages)]
ROUTES = [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]
