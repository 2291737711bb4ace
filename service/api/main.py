"""Every router of the API, in the order their routes are matched."""

from fastapi import APIRouter
from fastapi.routing import APIRoute

from service.api.routes import agents, aliases, docs, episodes, explain, health, versions

ROUTERS = [m.router for m in (agents, versions, aliases, episodes, explain, health, docs)]
ROUTES = [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]
api_router = APIRouter()
for router in ROUTERS:
    api_router.include_router(router)
