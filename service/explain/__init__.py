"""Answering /explain: where a question about an agent goes and where its answer is made.

A request's path, in order:
- `cache.AgentCache` gives the agent's definition and the loaded version, checked to be
  current by its stamp row (`freshness`); `loaded` reads them from the registry, behind one
  small interface per kind of model (`LoadedVersion`: a Q-table or a Q-network);
- `questions.ask` checks the question against the agent (states, actions, methods);
- `answers` computes every method's numbers for all the states at once, then the sentences
  and the JSON body (`batch_body` for large batches); `batching` lets the questions about a
  Q-network that wait together share one forward pass; `cache.AnswerCache` keeps the
  answers of discrete agents.
"""
