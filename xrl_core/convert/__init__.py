"""Trained Q-networks into ONNX, the service's portable format: any torch module, the agents
of `xrl train sorting`, Stable-Baselines3 DQN zips. Each export writes its own probes
(observations with the Q-values the source framework computed) for the registry to check."""
