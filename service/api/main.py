from fastapi import APIRouter

from service.api.routes import agents, aliases, episodes, explain, health, versions

ROUTERS = [m.router for m in (agents, versions, aliases, episodes, explain, health)]
api_router = APIRouter()
for router in ROUTERS:
    api_router.include_router(router)
