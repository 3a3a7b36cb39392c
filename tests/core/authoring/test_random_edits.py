"""Random sequences of timeline actions on real stories: after every step the document writes
XML that parses back to the same model and still resolves; undoing everything gives back the
story as it was."""
from __future__ import annotations

import random

import pytest

from core.authoring import block_edits as be
from core.authoring.layout import MAIN, layout
from core.authoring.palette import KINDS, add_act, add_block, move_to_lane, new_move
from core.commands import CommandStack
from core.errors import ShowFaceError
from core.fml import dumps, load, parse, resolve


def _step(rng: random.Random, doc, lay):
    own = [b for b in lay.blocks if b.editable]
    action = rng.choice(["add", "add", "move", "resize", "split", "delete", "lane", "act", "group"])
    t = rng.uniform(0, lay.duration_ms + 1500)
    if action == "add" or not own:
        lane = rng.choice([MAIN] + [ln.key for ln in lay.lanes])
        return add_block(doc, lay, new_move(rng.choice(KINDS)), t, lane)
    block = rng.choice(own)
    if action == "move":
        return be.move_block(doc, block, block.start_ms + rng.uniform(-800, 800))
    if action == "resize":
        edge = rng.choice(["start", "end"])
        at = (block.start_ms if edge == "start" else block.end_ms) + rng.uniform(-500, 800)
        return be.resize_block(doc, block, edge, at)
    if action == "split":
        return be.split_block(doc, block, rng.uniform(block.start_ms, block.end_ms))
    if action == "delete":
        return be.delete_block(doc, block)
    if action == "lane":
        return move_to_lane(doc, lay, block, t, rng.choice([MAIN] + [ln.key for ln in lay.lanes]))
    if action == "act":
        return add_act(doc)
    groups = [g for g in lay.groups if g.kind != "behaviour"]
    if not groups:
        return None
    group = rng.choice(groups)
    return be.resize_group(doc, group, group.end_ms + rng.uniform(-300, 900))


@pytest.mark.parametrize("story,seed", [("demo.fml", 1), ("demo.fml", 2), ("fig3-6-decision.fml", 3),
                                        ("fig3-7-static.fml", 4), ("fig3-8-events.fml", 0)])
def test_random_actions_keep_the_story_valid(assets, story, seed):
    doc = load(assets / "stories" / story)
    before = dumps(doc)
    rng = random.Random(seed)
    stack = CommandStack()
    done = 0
    for _ in range(40):
        lay = layout(doc)
        try:
            command = _step(rng, doc, lay)
        except ShowFaceError:
            continue                                  # refused with a message: nothing changed
        if command is None:
            continue
        command.do()                                  # the studio's trial (StorySession.check)
        try:
            resolve(doc)
        except ShowFaceError:
            command.undo()
            continue
        command.undo()
        stack.push(command)
        done += 1
        text = dumps(doc)
        assert parse(text) == doc, text
        resolve(doc)
    assert done >= 15
    while stack.undo():
        pass
    assert dumps(doc) == before
