"""Answering /explain: where a question about an agent goes and where its answer is made.

A request's path, in order:
- `cache.AgentCache` gives the agent's definition and the loaded version, checked to be
  current by its stamp row (`freshness`); `kinds` loads a version into its `ModelKind`
  (`loaded`: a Q-table, or a Q-network on ONNX Runtime, `onnx` and `runner`);
- `questions.ask` checks the question against the agent (states, actions, methods);
- `answer.explain` computes every method's numbers for all the states at once and gives the
  `Answer` (a value: numbers, evidence, calibration, hedges); `answer.sentences` has the
  renderer word it; `encode` writes its JSON once (`answers` runs the steps in order);
  `batching` lets the questions about a Q-network that wait together share one forward
  pass; `cache.AnswerCache` keeps the answers of discrete agents.
"""
