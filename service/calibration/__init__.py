"""Calibration of the stated probabilities against reported outcomes.

statements (what /explain said for a named episode, committed before the answer goes out),
scoring (at episode ingestion: statements resolved, episodes scored prequentially, sums added),
summary (the sums read back: the endpoint, the answers' calibration and hedge, the figure).
"""
