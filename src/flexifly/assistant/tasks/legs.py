"""A resolved leg's modality and decision, typed: a leg's are None only while its clarification is pending, and the
session asks that question before it runs any leg (``TaskPlan.needs_clarification``)."""

from __future__ import annotations

from flexifly.assistant.planning.plan import Decision, Leg, Modality, PlanError


def modality_of(leg: Leg) -> Modality:
    """``leg``'s modality; PlanError for a leg whose question is still pending."""
    if leg.modality is None:
        raise PlanError(f"the leg '{leg.text}' waits for an answer to its question (which criterion)")
    return leg.modality


def decision_of(leg: Leg) -> Decision:
    """``leg``'s decision; PlanError for a leg whose question is still pending."""
    if leg.decision is None:
        raise PlanError(f"the leg '{leg.text}' waits for an answer to its question (which criterion)")
    return leg.decision
