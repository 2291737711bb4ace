"""The xrl-explain HTTP service: a registry of agents and their explanations (FastAPI)."""
