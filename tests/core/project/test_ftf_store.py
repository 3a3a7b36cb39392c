"""The project's FTF folder in core.face.ftf's format: a copied demo library loads and saves
back unchanged (notes included); a changed FTF is written anew."""
from __future__ import annotations

import shutil

import numpy as np

from core.face import ftf as ftf_file
from core.project import ftf_store


def test_demo_library_round_trips_through_the_store(assets, tmp_path):
    folder = tmp_path / "ftf"
    shutil.copytree(assets / "demo" / "ftf", folder)
    before = {p.name: p.read_bytes() for p in folder.glob("*.json")}
    ftfs, problems = ftf_store.load_library(folder)
    assert problems == [] and len(ftfs) == len(before)
    ftf_store.save_library(ftfs, folder)
    assert {p.name: p.read_bytes() for p in folder.glob("*.json")} == before
    # into a new folder: core.face.ftf's files, the same names a character's library has
    fresh = tmp_path / "new"
    ftf_store.save_library(ftfs, fresh)
    for name, ftf in ftfs.items():
        path = fresh / ftf_store.file_name(name)
        ftf_file.save(ftf, tmp_path / "one.json")
        assert path.name in before and path.read_bytes() == (tmp_path / "one.json").read_bytes()


def test_a_changed_ftf_is_written_and_a_transition_has_its_name(assets, tmp_path):
    folder = tmp_path / "ftf"
    shutil.copytree(assets / "demo" / "ftf", folder)
    ftfs, _ = ftf_store.load_library(folder)
    smile = ftfs["expr:smile"]
    smile.mapping.lines["HighLipTop"].points = smile.mapping.lines["HighLipTop"].points * 2
    turn = ftf_file.FTF("head:yaw+30", smile.source, smile.mapping, from_state="expr:smile",
                        scaling=smile.scaling)
    ftfs[ftf_store.name_of(turn)] = turn
    ftf_store.save_library(ftfs, folder)
    assert (folder / "expr_smile__to__head_yawp30.json").is_file()
    again, problems = ftf_store.load_library(folder)
    assert problems == [] and "expr:smile->head:yaw+30" in again
    assert np.allclose(again["expr:smile"].mapping.lines["HighLipTop"].points,
                       smile.mapping.lines["HighLipTop"].points, atol=1e-6)
