"""User studies as HRI researchers run them: a definition (conditions, items, questionnaire,
consent and debrief), the assignment (block randomisation, balanced Latin squares), the
participant's way through it, the tidy export and the analysis."""
