"""Where the shipped models and dataset specs are found (a checkout: the repository's folders)."""

from pathlib import Path

from graspchain.paths import DATASETS_DIR, TRAINED_DIR, dataset_spec

ROOT = Path(__file__).resolve().parents[2]


def test_a_checkout_uses_the_repository_folders():
    assert TRAINED_DIR == ROOT / "trained" and (TRAINED_DIR / "global-bo.npz").is_file()
    assert DATASETS_DIR == ROOT / "datasets" and (DATASETS_DIR / "tabletop-small.toml").is_file()


def test_a_spec_name_is_the_shipped_spec(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert dataset_spec("tabletop-small") == str(ROOT / "datasets" / "tabletop-small.toml")
    (tmp_path / "tabletop-small").write_text("a file of that name wins")
    assert dataset_spec("tabletop-small") == "tabletop-small"


def test_paths_and_unknown_names_stay_as_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for spec in ("datasets/tabletop-small.toml", "./tabletop-small", "tabletop-small.toml", "no-such-spec",
                 str(tmp_path / "tabletop-small")):
        assert dataset_spec(spec) == spec
