"""The project folder: save, load, save-as, autosave and recovery, corrupt members. No Qt."""
from __future__ import annotations

import json

import numpy as np
import pytest

from core.commands import CommandStack
from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine
from core.project import ModelImage, Project, store
from core.project.commands import AddImage, AddStory, PutFtf, RemoveImage, SetState
from core.project.photos import import_photo, read_rgb
from core.project.states import check_state, ftf_name, imm_state


@pytest.fixture
def project(tmp_path, imm) -> Project:
    project = Project("people", tmp_path / "proj")
    stack = CommandStack()
    for name in ("01-1m.jpg", "01-2m.jpg"):
        stack.push(AddImage(project, "subject01", import_photo(project, imm / name, "subject01")))
    lip = FeatureLine([[250, 330], [300, 320], [350, 330]], [0, 1, 2])
    project.images()[0].features.lines["HighLipBottom"] = lip
    return project


def test_import_copies_photo_and_tags_imm_state(project):
    first, second = project.images()
    assert (first.state, second.state) == ("neutral", "expr:smile")
    assert project.path(first.image).is_file()
    assert read_rgb(project.path(first.image)).shape == (480, 640, 3)
    assert project.pairs("neutral", "expr:smile") == [(first, second)]
    assert {"HighLipTop", "LeftEyeTop", "Chin"} <= first.done()  # from the IMM .asf


def test_save_then_load_gives_the_same_project(project):
    store.save(project)
    again = store.load(project.folder)
    assert again.to_dict() == project.to_dict()
    assert [im.features for im in again.images()] == [im.features for im in project.images()]
    assert again.problems == []


def test_a_line_being_started_does_not_break_the_file(project):
    project.images()[0].features.lines["Hair"] = FeatureLine([[300, 100]])
    store.save(project)
    store.autosave(project)
    assert store.load(project.folder).problems == []
    assert "Hair" not in store.recover(project.folder).images()[0].features.lines
    assert "Hair" in project.images()[0].features.lines  # still there to go on marking


def test_save_as_copies_photos_to_the_new_folder(project, tmp_path):
    store.save(project)
    store.save(project, tmp_path / "copy")
    again = store.load(tmp_path / "copy")
    assert all((tmp_path / "copy" / im.image).is_file() for im in again.images())
    assert again.images()[0].features == project.images()[0].features


def test_corrupt_project_file_names_file_and_line(project):
    store.save(project)
    path = project.folder / "project.json"
    path.write_text(path.read_text()[:40] + "}{", encoding="utf-8")
    with pytest.raises(ShowFaceError) as err:
        store.load(project.folder)
    assert "project.json" in str(err.value) and err.value.line is not None


def test_corrupt_member_is_reported_and_the_rest_loads(project):
    store.save(project)
    first = project.images()[0]
    (project.folder / first.features_file).write_text("{not json", encoding="utf-8")
    data = json.loads((project.folder / "project.json").read_text())
    data["image_sets"][0]["images"].append({"state": "neutral"})  # no id, no image
    (project.folder / "project.json").write_text(json.dumps(data))
    again = store.load(project.folder)
    assert len(again.problems) == 2
    assert any(first.features_file in p for p in again.problems)
    assert len(again.images()) == 2 and again.images()[0].problem
    assert again.images()[0].features.lines == {} and again.images()[1].features.lines
    # saving keeps the unreadable file aside instead of losing it
    store.save(again)
    assert (project.folder / first.features_file).with_suffix(".json.corrupt").is_file()
    assert store.load(project.folder).problems == []


def test_autosave_and_recover_after_a_crash(project):
    store.save(project)
    assert not store.has_recovery(project.folder)
    project.images()[1].features.points["Chin"] = np.array([310.0, 430.0])
    store.autosave(project)
    assert store.has_recovery(project.folder)
    on_disk = store.load(project.folder)
    assert not np.allclose(on_disk.images()[1].features.points["Chin"], [310, 430])
    recovered = store.recover(project.folder)
    assert np.allclose(recovered.images()[1].features.points["Chin"], [310, 430])
    store.save(recovered)
    assert not store.has_recovery(project.folder)


def test_structure_commands_undo(project):
    stack = CommandStack()
    seen = []
    project.events.images.connect(seen.append)
    image_id = project.images()[1].id
    stack.push(SetState(project, image_id, "head:yaw+30"))
    assert project.image(image_id).state == "head:yaw+30"
    stack.push(RemoveImage(project, image_id))
    assert len(project.images()) == 1
    stack.push(PutFtf(project, "expr:smile", {"kind": "test"}))
    assert "expr:smile" in project.ftfs
    stack.undo(), stack.undo(), stack.undo()
    assert project.image(image_id).state == "expr:smile" and not project.ftfs
    assert seen.count("subject01") == 4


def test_state_tags():
    assert check_state("head:yaw-30") == "head:yaw-30"
    with pytest.raises(ShowFaceError):
        check_state("happy")
    assert ftf_name("neutral", "expr:smile") == "expr:smile"
    assert imm_state("07-3f.jpg") == "head:yaw-30"


def test_demo_project_has_a_photo(tmp_path):
    from core.project.demo import make_demo_project

    project = make_demo_project(tmp_path / "demo")
    (image,) = project.images()
    assert read_rgb(project.path(image.image)).ndim == 3
    assert store.load(tmp_path / "demo").to_dict() == project.to_dict()


def test_learn_ftf_from_imm_pair_saves_and_loads(project):
    from core.face import ftf
    from core.project.learning import default_transitions, learn_jobs, learning_jobs

    assert default_transitions(project) == [("neutral", "expr:smile")]
    seen = []
    learned = learn_jobs(learning_jobs(project, default_transitions(project)), progress=seen.append)
    assert list(learned) == ["expr:smile"] and seen == [1.0]
    assert learn_jobs(learning_jobs(project, [("neutral", "expr:smile")]), cancelled=lambda: True) == {}
    project.ftfs.update(learned)
    store.save(project)
    assert (project.folder / "ftf" / "expr_smile.json").is_file()  # a character's library layout
    again = store.load(project.folder)
    base = project.images()[0].features
    moved = ftf.apply(again.ftfs["expr:smile"], base, 1.0)
    expect = ftf.apply(learned["expr:smile"], base, 1.0)
    assert np.allclose(moved.all_points(), expect.all_points(), atol=1e-6)
    assert not np.allclose(moved.all_points(), base.all_points())


def test_stories_are_listed_and_saved(project):
    stack = CommandStack()
    (project.folder / "stories").mkdir(parents=True, exist_ok=True)
    (project.folder / "stories" / "hello.fml").write_text("<fml/>", "utf-8")
    stack.push(AddStory(project, "stories/hello.fml"))
    stack.push(AddStory(project, "stories/hello.fml"))
    assert project.stories == ["stories/hello.fml"]
    store.save(project)
    assert store.load(project.folder).stories == ["stories/hello.fml"]
    stack.undo()
    stack.undo()
    assert project.stories == []


def test_salvage_rebuilds_a_project_whose_file_is_corrupt(project):
    store.save(project)
    (project.folder / "project.json").write_text("garbage", "utf-8")
    with pytest.raises(ShowFaceError) as err:
        store.load(project.folder)
    rebuilt = store.salvage(project.folder, err.value)
    assert [im.image for im in rebuilt.images()] == [im.image for im in project.images()]
    assert [im.state for im in rebuilt.images()] == ["neutral", "expr:smile"]  # IMM names
    assert rebuilt.images()[1].features == project.images()[1].features
    assert "project.json" in rebuilt.problems[0]
    store.save(rebuilt)
    assert (project.folder / "project.json.corrupt").read_text() == "garbage"
    assert store.load(project.folder).problems == []


def test_character_from_a_marked_photo_loads_as_a_character(project):
    from core.character.bundle import load_character
    from core.project.characters import character_path, export_character
    from core.project.commands import AddCharacter
    from core.project.learning import learn_jobs, learning_jobs

    project.ftfs.update(learn_jobs(learning_jobs(project, [("neutral", "expr:smile")])))
    first = project.images()[0]
    ref = export_character(project, first.id, "Subject one")
    stack = CommandStack()
    stack.push(AddCharacter(project, ref))
    character = load_character(character_path(project, ref))
    assert character.name == "Subject one" and character.image.shape == (480, 640, 3)
    assert character.features.lines.keys() == first.features.lines.keys()
    assert [p.name for p in character.ftf_files()] == ["expr_smile.json"]
    store.save(project)
    assert [c.name for c in store.load(project.folder).characters] == ["Subject one"]
    stack.undo()
    assert project.characters == []
    blank = ModelImage("blank", first.image, "neutral", "", FaceFeatures())
    stack.push(AddImage(project, "blank", blank))
    with pytest.raises(ShowFaceError):
        export_character(project, "blank", "x")  # nothing marked on it yet


def test_salvage_finds_the_characters_and_stories_in_the_folder(tmp_path):
    from core.project.demo import make_demo_project
    demo = make_demo_project(tmp_path / "demo")
    assert demo.characters, "the demo project has a character"
    (demo.folder / "stories").mkdir(exist_ok=True)
    (demo.folder / "stories" / "hello.fml").write_text("<fml><story/></fml>", "utf-8")
    (demo.folder / "project.json").write_text("{not json", "utf-8")
    with pytest.raises(ShowFaceError) as err:
        store.load(demo.folder)
    rebuilt = store.salvage(demo.folder, err.value)
    assert [(c.name, c.folder) for c in rebuilt.characters] == [
        (c.name, c.folder) for c in demo.characters]
    assert "stories/hello.fml" in rebuilt.stories
