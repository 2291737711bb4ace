"""The Q-network architectures the project knows, built by name from a JSON-able spec.

Weights travel as safetensors only: a client names an architecture from this fixed list
and sends tensors, never code or pickles.
"""

from __future__ import annotations

from typing import Any, Literal

import torch
from safetensors.torch import load as load_safetensors
from safetensors.torch import save as save_safetensors
from torch import nn

Head = Literal["softmax", "linear"]


class UnknownArchitecture(ValueError):
    def __init__(self, name: str):
        super().__init__(f"unknown architecture {name!r}; expected one of {sorted(ARCHITECTURES)}")
        self.name = name


class PaperCNN(nn.Module):
    """The paper's CNN (section 5): 64x64x3 in; conv 8x8/4, 4x4/8, 2x2/16, each + 2x2 max-pool;
    dense 256; one output per action, through a softmax as in the paper or a linear head.

    With `success_head`, a second output of the same size, through a sigmoid, holds the
    learning-based P-values (Eq. learning with function approximation). With `dueling`, Q is
    a state value plus zero-mean advantages (Wang et al., 2016), before the head's softmax.
    """

    def __init__(self, n_actions: int = 4, head: Head = "softmax", success_head: bool = False,
                 in_channels: int = 3, size: int = 64, dueling: bool = False):
        super().__init__()
        if head not in ("softmax", "linear"):
            raise ValueError(f"head must be 'softmax' or 'linear', got {head!r}")
        self.head = head
        self.features = nn.Sequential(
            nn.Conv2d(in_channels, 4, 8), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(4, 8, 4), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(8, 16, 2), nn.ReLU(), nn.MaxPool2d(2),
            nn.Flatten(),
        )
        with torch.no_grad():
            n_flat = self.features(torch.zeros(1, in_channels, size, size)).shape[1]
        self.dense = nn.Sequential(nn.Linear(n_flat, 256), nn.ReLU())
        self.q_out = nn.Linear(256, n_actions)  # with `dueling`, the advantage stream
        self.v_out = nn.Linear(256, 1) if dueling else None
        self.p_out = nn.Linear(256, n_actions) if success_head else None

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Q-values for a batch of images (N, 3, 64, 64) in [0, 1]."""
        return self.forward_both(x)[0]

    def forward_both(self, x: torch.Tensor, detach_success: bool = False
                     ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """(Q-values, P-values or None) from one pass through the shared trunk.

        With `detach_success`, the success head's gradient stops at the trunk, so learning
        P-values beside Q leaves the agent's features (and so its behaviour) unchanged.
        """
        z = self.dense(self.features(x))
        q = self.q_out(z)
        if self.v_out is not None:
            q = dueling_q(self.v_out(z), q)
        if self.head == "softmax":
            q = torch.softmax(q, dim=-1)
        p = None
        if self.p_out is not None:
            p = torch.sigmoid(self.p_out(z.detach() if detach_success else z))
        return q, p


def dueling_q(value: torch.Tensor, advantage: torch.Tensor) -> torch.Tensor:
    """Q = V + (A - mean_a A), Wang et al. (2016) Eq. 9: the mean makes V and A identifiable."""
    return value + advantage - advantage.mean(dim=1, keepdim=True)


class MLP(nn.Module):
    """A fully connected Q-network for vector observations."""

    def __init__(self, n_inputs: int, n_actions: int, hidden: list[int] | None = None,
                 success_head: bool = False):
        super().__init__()
        layers: list[nn.Module] = []
        width = n_inputs
        for h in hidden or [64, 64]:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        self.trunk = nn.Sequential(nn.Flatten(), *layers)
        self.q_out = nn.Linear(width, n_actions)
        self.p_out = nn.Linear(width, n_actions) if success_head else None

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.forward_both(x)[0]

    def forward_both(self, x: torch.Tensor, detach_success: bool = False
                     ) -> tuple[torch.Tensor, torch.Tensor | None]:
        z = self.trunk(x)
        p = None
        if self.p_out is not None:
            p = torch.sigmoid(self.p_out(z.detach() if detach_success else z))
        return self.q_out(z), p


ARCHITECTURES: dict[str, type[nn.Module]] = {"paper-cnn": PaperCNN, "mlp": MLP}


def build_network(architecture: str, spec: dict[str, Any]) -> nn.Module:
    """Instantiate a known architecture from its keyword arguments (a JSON object)."""
    if architecture not in ARCHITECTURES:
        raise UnknownArchitecture(architecture)
    try:
        return ARCHITECTURES[architecture](**spec)
    except TypeError as e:
        raise ValueError(f"bad spec for architecture {architecture!r}: {e}") from e


def weights_to_bytes(net: nn.Module) -> bytes:
    """The network's weights as a safetensors file."""
    return save_safetensors({k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()})


def load_weights(net: nn.Module, data: bytes) -> nn.Module:
    """Load safetensors bytes into `net`; names and shapes must match exactly (ValueError)."""
    try:
        tensors = load_safetensors(data)
    except Exception as e:  # safetensors raises its own error types for malformed files
        raise ValueError(f"not a valid safetensors file: {e}") from e
    expected = net.state_dict()
    missing = sorted(set(expected) - set(tensors))
    extra = sorted(set(tensors) - set(expected))
    if missing or extra:
        raise ValueError(
            f"weights do not fit the architecture: missing {missing}, unexpected {extra}"
        )
    for k, v in tensors.items():
        if tuple(v.shape) != tuple(expected[k].shape):
            raise ValueError(f"tensor {k!r} has shape {tuple(v.shape)}, "
                             f"expected {tuple(expected[k].shape)}")
        if not torch.isfinite(v).all():
            raise ValueError(f"tensor {k!r} contains NaN or infinite values")
    net.load_state_dict({k: v.to(expected[k].dtype) for k, v in tensors.items()}, strict=True)
    return net.eval()
