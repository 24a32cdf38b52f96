"""``rules://``: the embedded offline planner. Deterministic, fast, no model weights.

How a command becomes legs:

1. :func:`~flexifly.assistant.planning.text.tokenise` normalises, folds phrases ("out of" -> one token), lemmatises
   ("warmest" -> "warm") and repairs typos.
2. The words are split into segments at conjunctions ("and", "then", ",") and each segment gets a kind: actuation
   (an imperative delivery verb), surveillance (a watch verb, or "tell me" + "if/when"), state (a yes/no question or
   "check if"), sensing (a criterion or a vague word about a place), find (an object to look for), or a fragment that
   continues the segment before it ("bring me my medicine *and a snack*", "most humid *and brightest*").
3. Each segment's details come from the tables in :mod:`~flexifly.assistant.planning.lexicon`: criteria with
   negations applied, places, objects, payloads, destinations, events and watch durations.
4. Segments become legs in order; a destination that needs sensing ("put poison in the warmest area") becomes a
   sensing leg followed by the actuation leg that delivers to its result; a vague criterion leaves the leg pending
   with a :class:`~flexifly.assistant.planning.plan.Question`.

The steps live in their own modules: :mod:`.refusals`, :mod:`.criteria`, :mod:`.spans`, :mod:`.segments`,
:mod:`.legs` and :mod:`.builder`; this one holds the planner, its embedding stage setting and its registry factory.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence

from flexifly.assistant.planning import embedding
from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.builder import Builder, merge_repeats, name_items, name_single_kinds
from flexifly.assistant.planning.criteria import extract_criteria
from flexifly.assistant.planning.legs import (
    Act,
    Sense,
    act_of,
    carry_found,
    condition_leg,
    find_leg,
    measure_of,
    sense_of,
)
from flexifly.assistant.planning.places import FloorItem, find_mentions
from flexifly.assistant.planning.plan import (
    Decision,
    Leg,
    Modality,
    NotUnderstoodError,
    PlanError,
    Target,
    TargetKind,
    TaskClass,
    TaskPlan,
)
from flexifly.assistant.planning.questions import check_modules
from flexifly.assistant.planning.refusals import (
    CAN_DO,
    refuse_other_jobs,
    refuse_switching,
    unknown_names,
    validate_command,
)
from flexifly.assistant.planning.segments import (
    Segment,
    classify,
    drop_context,
    split_segments,
    strip_context,
)
from flexifly.assistant.planning.spans import payload_of, places_in, rooms_named
from flexifly.assistant.planning.text import Word, known_words, lemmatise, tokenise
from flexifly.registry import Address


class RulesPlanner:
    """The offline planner (``rules://``). ``modules``: the sensing modules the space has (None = all)."""

    address = "rules://"

    def __init__(
        self,
        modules: Collection[Modality] | None = None,
        people: Collection[str] = (),
        semantic: embedding.SemanticStage | None = None,
        floor: Sequence[FloorItem] = (),
    ) -> None:
        self.modules = frozenset(modules) if modules is not None else None
        names = sorted({n.lower() for n in people if n.isalpha()}, key=len, reverse=True)
        self._names = re.compile(r"\b(?:" + "|".join(names) + r")\b", re.IGNORECASE) if names else None
        self.semantic = semantic
        self.floor = tuple(floor)
        self.address = "rules://" if semantic is None else "rules://?embeddings=on"

    def warm_up(self) -> None:
        """Load the embedding stage's model and examples now (a server or benchmark, before its first command)."""
        if self.semantic is not None:
            self.semantic.load()

    def plan(self, command: str) -> TaskPlan:
        """Turn ``command`` into a :class:`TaskPlan`; :class:`PlanError` when it cannot be understood.

        With the embedding stage, unknown spans are first read as the lexicon words they are nearest to (the rules
        then plan the command as usual), and a command the rules make nothing of becomes a question for the task
        it is nearest to."""
        text = validate_command(command)
        mentions = find_mentions(text, self.floor) if self.floor else []
        said = text
        for m in reversed(mentions):  # "Anna's desk" -> "the desk" for the rules; the item is named after
            said = f"{said[: m.start]}the {m.kind.replace('_', ' ')}{said[m.end :]}"
        said, kind = self._stand_in(said)
        if not mentions and kind is None:
            return (
                name_single_kinds(self._plan_words(text), self.floor)
                if self.floor
                else self._plan_words(text)
            )
        plan = self._plan_words(said).model_copy(update={"command": text})
        if (
            kind is not None
        ):  # the stand-in back to the floor plan's own word (targets, clause texts, options)
            plan = TaskPlan.model_validate_json(plan.model_dump_json().replace(lx.FLOOR_KIND_STAND_IN, kind))
        return name_single_kinds(name_items(plan, mentions), self.floor)

    def _stand_in(self, text: str) -> tuple[str, str | None]:
        """A kind of the floor plan's items that the lexicon does not know ("ottoman", "recliner") is a place all
        the same: the rules read it as ``FLOOR_KIND_STAND_IN`` (one such kind per command, the first said) and
        the plan names it again after."""
        known = known_words()
        for kind in sorted({i.kind.replace("_", " ") for i in self.floor}, key=text.lower().find):
            if " " in kind or kind in known or lemmatise(kind) in known:
                continue
            pattern = re.compile(rf"\b{re.escape(kind)}s?\b", re.IGNORECASE)
            if pattern.search(text):
                return pattern.sub(lx.FLOOR_KIND_STAND_IN, text), kind
        return text, None

    def _plan_example(self, command: str) -> TaskPlan:
        """A question's example command, planned by the rules alone for the same modules."""
        return RulesPlanner(self.modules).plan(command)

    def _plan_words(self, text: str) -> TaskPlan:
        """The rules' plan, with the embedding stage's help when there is one."""
        if self.semantic is None:
            return self._plan(text)
        return self._known_payloads(self._plan_semantic(text))

    def _known_payloads(self, plan: TaskPlan) -> TaskPlan:
        """A delivery's payload the tables do not know ("a cupcake") read as the station's payload it is nearest
        to (snack), when the stage is sure; the person's words stay in the leg's text."""
        if self.semantic is None:
            return plan
        legs = list(plan.legs)
        for i, leg in enumerate(legs):
            known = set(lx.PAYLOADS.values())
            to_animal = any(t.label in lx.ANIMALS for t in leg.targets)  # an animal's food is its own
            if (
                leg.task_class is TaskClass.ACTUATION
                and leg.payload
                and leg.payload not in known
                and not to_animal
            ):
                meant = self.semantic.payload_of(leg.payload)
                if meant is not None:
                    legs[i] = leg.model_copy(update={"payload": meant})
        return plan if legs == list(plan.legs) else plan.model_copy(update={"legs": legs})

    def _plan_semantic(self, text: str) -> TaskPlan:
        """The rules' plan of ``text`` with its unknown spans read by the stage, or a question for the task the
        whole command is nearest to when the rules make nothing of it."""
        if self.semantic is None:
            return self._plan(text)
        rewritten, subs = self.semantic.rewrite(text)
        if subs:
            try:
                plan = self._plan(rewritten)
                return plan.model_copy(update={"command": text})
            except PlanError:
                pass
        try:
            return self._plan(text)
        except NotUnderstoodError:
            task, similarity = self.semantic.task_of(text)
            if similarity < embedding.TASK_MIN_SIMILARITY:
                raise
            return self._ask_for_task(text, task)

    def _ask_for_task(self, text: str, task: str) -> TaskPlan:
        """A plan of one pending leg of ``task`` and the question that completes it."""
        b = Builder(self.modules, self._plan_example)
        seg = Segment(words=tokenise(text))
        if task == "sense":
            b.sense(Sense(pairs=[], vague=None, places=[], text=seg.text))
        elif task == "actuation":
            b.act(Act(None, [], None, False, seg.text))
        else:
            b.condition(TaskClass(task), seg, None)
        return TaskPlan(command=text, legs=b.legs, clarifications=b.questions)

    def _plan(self, text: str) -> TaskPlan:
        # a person's name is a person (the cameras see people, not who they are)
        said = strip_context(text)
        words = tokenise(unknown_names(self._names.sub("the person", said) if self._names else said))
        refuse_switching(words)
        refuse_other_jobs(words)
        segments = split_segments(words)
        content = [w for w in words if w.lemma not in lx.POLITE]
        command_start = content[0].lemma if content else None
        for seg in segments:
            classify(seg, command_start)
        segments = drop_context(segments)
        b = Builder(self.modules, self._plan_example)
        pending_sense: Sense | None = None
        prev: Segment | None = None
        prev_act: Act | None = None
        for seg in segments:
            kind = seg.kind
            if kind == "fragment" and prev is None and any(w.lemma in lx.OBJECTS for w in seg.words):
                kind = "find"  # "my phone?"
            if kind == "fragment" and prev is not None:
                kind = prev.kind
                if kind == "act" and extract_criteria(seg.words).pairs and prev_act and prev_act.sense:
                    kind = "sense"
            if kind not in ("sense", "measure") and pending_sense is not None:
                b.sense(pending_sense)
                pending_sense = None
            if kind == "act" and (note := carry_found(seg, b.legs)) is not None:
                b.notes.append(note)  # "find my keys and bring them to me": find them, say why not the rest
                prev = seg
                continue
            if kind == "act":
                act = act_of(seg, seg.act_at) if seg.act_at >= 0 else self._continuation(seg, prev_act)
                if (
                    prev_act is not None
                    and prev_act.sense is not None
                    and act.sense is None
                    and seg.act_at < 0
                ):
                    act.sense, act.refers_back = None, True
                b.act(act)
                prev_act = act
            elif kind == "sense":
                try:
                    s = sense_of(seg)
                except PlanError as exc:
                    if not extract_criteria(words).pairs:
                        raise
                    # "somewhere quiet and warm": what no module senses is said, the rest is planned
                    b.notes.append(f"{exc}.")
                    prev = seg
                    continue
                if (
                    prev_act is not None
                    and prev_act.sense is not None
                    and prev is not None
                    and prev.kind == "act"
                ):
                    # "put poison in the darkest and warmest corner": more criteria for the same destination
                    self._extend_destination(b, prev_act, s)
                elif (
                    pending_sense is not None
                    and not pending_sense.measure
                    and (not pending_sense.places or not s.places or pending_sense.places == s.places)
                ):
                    pending_sense.merge(s)
                else:
                    if pending_sense is not None:
                        b.sense(pending_sense)
                    pending_sense = s
            elif kind == "measure":
                # "what's the temperature in the kitchen and in the bedroom", "... and the humidity"
                m = measure_of(seg, self.modules)
                p = pending_sense
                if (
                    p is not None
                    and p.measure
                    and (not m.pairs or not m.places or not p.places or p.places == m.places)
                ):
                    p.merge(m)
                else:
                    if pending_sense is not None:
                        b.sense(pending_sense)
                    pending_sense = m if m.pairs else None
            elif kind == "describe":
                places = [t for t in places_in(seg.words) if t.label in lx.FURNITURE or " " in t.label]
                places = places or rooms_named(seg.words)  # "what is in the living room?": that room
                last = b.legs[-1] if b.legs else None
                back = bool({"it", "there", "them"} & set(seg.lemmas)) and prev is not None
                looked = (
                    [t for t in places_in(prev.words) if t.label in lx.FURNITURE] if back and prev else []
                )
                if (
                    not places
                    and looked
                    and last is not None
                    and last.pending
                    and last.task_class in (TaskClass.ID, TaskClass.STATE)
                ):
                    # "look at the desk and tell me what's on it": the desk, described (not a search for nothing)
                    b.legs.pop()
                    b.questions[:] = [q for q in b.questions if q.leg != len(b.legs)]
                    places, last = looked, (b.legs[-1] if b.legs else None)
                if not places and last is not None and last.decision is Decision.DESCRIBE:
                    prev = seg
                    continue  # "look around the kitchen and tell me what you see": the same description
                b.legs.append(
                    Leg(
                        task_class=TaskClass.STATE,
                        modality=Modality.CAMERA,
                        decision=Decision.DESCRIBE,
                        targets=places,
                        text=seg.text,
                    )
                )
            elif kind in ("state", "surv"):
                task = TaskClass.STATE if kind == "state" else TaskClass.SURVEILLANCE
                b.condition(task, seg, condition_leg(seg, task))
            elif kind == "find":
                leg = find_leg(seg)
                refers_back = bool({"it", "them", "they"} & set(seg.lemmas)) and bool(b.legs)
                if leg is not None or not refers_back:  # "... and now it's gone": the thing already asked for
                    b.condition(TaskClass.ID, seg, leg)
            prev = seg if seg.kind != "fragment" or prev is None else prev
        if pending_sense is not None:
            b.sense(pending_sense)
        merge_repeats(b.legs, b.questions)
        wanted = next((lx.PAYLOADS[w.lemma] for w in words if w.lemma in lx.PAYLOADS), None)
        if not b.legs and wanted is not None:  # "I could murder a biscuit": nothing else asked, so bring it
            b.act(
                Act(wanted, [Target(label="person waving", kind=TargetKind.PERSON)], None, False, text[:200])
            )
        if not b.legs:
            raise NotUnderstoodError(f'I could not tell what to do from "{text[:80]}". {CAN_DO}.')
        plan = TaskPlan(command=text, legs=b.legs, clarifications=b.questions, notes=b.notes)
        return check_modules(plan, self.modules) if self.modules is not None else plan

    @staticmethod
    def _continuation(seg: Segment, prev: Act | None) -> Act:
        """ "... and a snack": another delivery to the same destination, unless the fragment names its own."""
        words = seg.words
        cut = next((i for i, w in enumerate(words) if w.lemma in lx.PREPOSITIONS), len(words))
        payload = payload_of(words[:cut])
        if payload is None:
            raise PlanError(f'I could not tell what else to deliver in "{seg.text}"')
        if cut < len(words):
            fake = Segment(words=[Word(raw="bring", lemma="bring"), *words])
            return act_of(fake, 0)
        dest = prev.destination if prev else [Target(label="person waving", kind=TargetKind.PERSON)]
        return Act(payload, dest, None, bool(prev and (prev.sense or prev.refers_back)), seg.text)

    @staticmethod
    def _extend_destination(b: Builder, act: Act, extra: Sense) -> None:
        """Insert sensing legs for extra destination criteria before the actuation leg that uses them."""
        act_leg = b.legs.pop()
        source = act_leg.deliver_to_leg if act_leg.deliver_to_leg is not None else len(b.legs) - 1
        group = range(source - max(len(act.sense.pairs) if act.sense else 1, 1) + 1, source + 1)
        if act.sense is not None and act.sense.generic and extra.places:
            for i in group:  # "in the darkest and warmest corner": the corners, not everywhere
                b.legs[i] = b.legs[i].model_copy(update={"targets": extra.places})
        places = b.legs[source].targets
        for modality, decision in extra.pairs:
            if all(leg.modality is not modality for leg in b.legs[source:]):
                b.legs.append(
                    Leg(
                        task_class=TaskClass.ID,
                        modality=modality,
                        decision=decision,
                        targets=places,
                        text=extra.text,
                    )
                )
        b.last_sense = len(b.legs) - 1
        b.legs.append(act_leg.model_copy(update={"deliver_to_leg": b.last_sense}))


def semantic_stage(setting: str | None) -> embedding.SemanticStage | None:
    """The embedding stage for ``?embeddings=``: ``on`` (needs the extra), ``off``, or ``auto`` / unset (used when
    the extra is installed; without it the planner says once in the log that it would help)."""
    value = (setting or "auto").strip().lower()
    if value not in ("on", "off", "auto"):
        raise PlanError(f"rules://?embeddings={setting}: expected on, off or auto")
    if value == "off":
        return None
    if value == "auto" and not embedding.embeddings_available():
        embedding.say_once_extra_missing()
        return None
    return embedding.default_stage()


def from_address(
    address: Address,
    modules: Collection[Modality] | None = None,
    people: Collection[str] = (),
    floor: Sequence[FloorItem] = (),
    **_: object,
) -> RulesPlanner:
    """Registry factory for ``rules://``; ``modules`` or ``?modules=temperature,light`` limit the modules;
    ``people`` are the names of the space's people; ``floor`` the floor plan's items (names said in commands,
    ``places.floor_items``); ``?embeddings=on|off|auto`` the learned stage (default auto:
    on when the ``embeddings`` extra is installed)."""
    semantic = semantic_stage(address.query.get("embeddings"))
    raw = address.query.get("modules")
    if raw is None:
        return RulesPlanner(modules=modules, people=people, semantic=semantic, floor=floor)
    try:
        modules = [Modality(m.strip()) for m in raw.split(",") if m.strip()]
    except ValueError as exc:
        known = ", ".join(m.value for m in Modality)
        raise PlanError(f"rules://?modules= lists an unknown module ({exc}); known: {known}") from exc
    return RulesPlanner(modules=modules, people=people, semantic=semantic, floor=floor)
