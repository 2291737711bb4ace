"""Request bodies the service tests share."""

from __future__ import annotations

from typing import Any

import numpy as np

NAV_ACTIONS = [{"id": "left", "phrase": "move to the left"},
               {"id": "right", "phrase": "move to the right"},
               {"id": "stay", "phrase": "stay in the same room"}]


def tabular_agent(name: str = "nav", n: int = 7, **kw: Any) -> dict[str, Any]:
    body = {"name": name, "goal": "reaching the table", "actions": NAV_ACTIONS,
            "observation": {"type": "discrete", "n": n,
                            "labels": [f"room {i}" for i in range(n)]},
            "r_t": 1.0, "sigma": 0.0, "gamma": 0.9, "temperature": 0.25}
    body.update(kw)
    return body


def vector_agent(name: str = "vec") -> dict[str, Any]:
    """An agent of four-number observations and two actions, for the ONNX tests."""
    return {"name": name, "goal": "balancing the pole",
            "actions": [{"id": "left", "phrase": "push left"},
                        {"id": "right", "phrase": "push right"}],
            "observation": {"type": "box", "shape": [4], "dtype": "float32"},
            "r_t": 1.0, "gamma": 0.9}


def upload(client: Any, data: bytes, name: str = "vec", **form: str) -> Any:
    """An ONNX model uploaded as a new version of `name`, with `form`'s fields besides."""
    return client.post(f"/v1/agents/{name}/versions/network",
                       data={"architecture": "onnx", **form},
                       files={"model": ("m.onnx", data, "application/octet-stream")})


def tables(tables: dict[str, np.ndarray], **kw: Any) -> dict[str, Any]:
    body: dict[str, Any] = {k: v.tolist() for k, v in tables.items()}
    body.update(kw)
    return body


def messages(response: Any) -> str:
    """Every message of an error response, joined (for asserting on the words)."""
    detail = response.json()["detail"]
    if isinstance(detail, str):
        return detail
    return " | ".join(d["msg"] for d in detail)


def locs(response: Any) -> list[list[Any]]:
    return [d["loc"] for d in response.json()["detail"]]

