"""The paper's experiments, reproducible from the CLI."""
