"""The registry: agents, versions and their artifacts, aliases, and transition logs.

- `artifacts`: how tables are stored (.npy, checked by sha256)
- `networks`: how Q-networks are checked and stored
- `rules`: aliases and `latest`, the version a request gets, the methods a version answers
- `crud`: agents, versions and aliases, rows in and rows out
- `episodes`: episode ingestion into the memory counts
"""
