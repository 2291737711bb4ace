"""The tidy export (one row per response, as pandas and R read it) and its codebook."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from service.models import Rating, Study, StudyParticipant, StudyResponse
from service.schemas.studies import Codebook, RatingPublic, ResponseRow
from service.studies.flow import definition

COLUMNS: dict[str, str] = {
    "study": "The study's name.",
    "version": "The version of its definition the responses were given under.",
    "participant": "The participant's pseudonymous code.",
    "condition": "The condition the response was given in (questionnaire rows: the "
                 "participant's condition between subjects, empty within).",
    "order": "The participant's conditions in the order met, joined by `>`.",
    "trial": "The trial's number for this participant, 1 first (empty: the questionnaire).",
    "state": "The state shown, as the study names it.",
    "chosen_action": "The action the robot chose in that state.",
    "style": "How the explanation was shown: none, q_value or probability.",
    "method": "The probability-of-success method behind the numbers shown.",
    "explanation": "The sentence shown (empty: none was).",
    "counterfactuals": "Why not each other action, as shown (CSV: joined by ` | `).",
    "item": "The item's id (see `items` and `questionnaire`).",
    "response": "The response as given: a Likert item's integer, a choice's value.",
    "score": "The number analysed: the Likert value (reverse-scored items: min + max - "
             "response), a choice's score.",
    "shown_at": "When the trial was shown (UTC, ISO 8601).",
    "responded_at": "When the response was given (UTC, ISO 8601).",
}
"""The export's columns, in order, and what each holds: the codebook's first part."""


def rows(session: Session, study: Study) -> list[ResponseRow]:
    """Every response of `study`, in the order given."""
    d = definition(study)
    sequences: dict[str, list[str] | None] = {
        code: seq for code, seq in session.execute(
            select(StudyParticipant.participant, StudyParticipant.sequence)
            .where(StudyParticipant.study_id == study.id))}
    q = (select(StudyResponse, Rating).outerjoin(Rating, Rating.id == StudyResponse.trial_id)
         .where(StudyResponse.study_id == study.id).order_by(StudyResponse.id))
    out = []
    for r, t in session.execute(q):
        seq = sequences.get(r.participant) or []
        if t is not None:
            condition = t.condition or t.style
        else:
            condition = seq[0] if d.design == "between" and seq else ""
        out.append(ResponseRow(
            study=study.name, version=study.version, participant=r.participant,
            condition=condition, order=">".join(seq), trial=r.number or None,
            state=t.state if t else None, chosen_action=t.chosen_action if t else None,
            style=t.style if t else None, method=t.method if t else None,
            explanation=t.explanation if t else None,
            counterfactuals=(t.counterfactuals or []) if t else None, item=r.item,
            response=r.response, score=r.score, shown_at=t.created_at if t else None,
            responded_at=r.created_at))
    return out


def to_csv(data: Iterable[ResponseRow]) -> str:
    """CSV of the export; a cell a spreadsheet would run as a formula is quoted with '."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in data:
        d = r.model_dump(mode="json")
        if d["counterfactuals"] is not None:
            d["counterfactuals"] = " | ".join(d["counterfactuals"])
        w.writerow([cell(d[c]) for c in COLUMNS])
    return out.getvalue()


def cell(v: Any) -> Any:
    if isinstance(v, str) and v[:1] in ("=", "+", "-", "@", "\t", "\r"):
        return "'" + v
    return "" if v is None else v


def codebook(study: Study) -> Codebook:
    d = definition(study)
    return Codebook(study=study.name, version=study.version, design=d.design, columns=COLUMNS,
                    conditions=d.conditions, items=d.items, questionnaire=d.questionnaire)


def ratings(session: Session, study: Study) -> list[RatingPublic]:
    """The responses to the study's first per-trial item as ratings of its trials (the export
    of studies before they had several items)."""
    first = definition(study).items[0].id
    q = (select(StudyResponse, Rating).join(Rating, Rating.id == StudyResponse.trial_id)
         .where(StudyResponse.study_id == study.id, StudyResponse.item == first)
         .order_by(StudyResponse.id))
    return [RatingPublic(id=t.id, study=study.name, participant=t.participant,
                         source=t.source, agent=t.agent, version=t.version, state=t.state,
                         chosen_action=t.chosen_action, style=t.style,
                         method=t.method,  # type: ignore[arg-type]
                         explanation=t.explanation,
                         rating=int(r.response) if r.response.isdigit() else round(r.score),
                         shown_at=t.created_at, rated_at=r.created_at)
            for r, t in session.execute(q)]
