"""``graspchain bench``: every topic maps to a script of bench/, options pass through."""

from grasping.cli.bench import BENCH_DIR, TOPICS
from grasping.cli.main import build_parser, main


def test_every_topic_has_its_script():
    for topic in TOPICS:
        assert (BENCH_DIR / f"{topic}.py").is_file(), topic
    args = build_parser().parse_args(["bench", "scale", "--", "--scenes", "2", "--json"])
    assert args.topic == "scale" and args.args[-3:] == ["--scenes", "2", "--json"]


def test_options_reach_the_script(capsys):
    assert main(["bench", "bo_acquisition", "--", "--help"]) == 0
