"""``scanray render --help`` shows its options in named groups, none left in the flat block."""

from scanray.cli import build_parser

GROUPS = ("camera and sampling", "accelerators (ray tracer)", "rasteriser (--renderer raster)",
          "output", "cluster and checkpoints", "animation")


def _render_parser():
    p = build_parser()
    sub = next(a for a in p._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices["render"]


def test_every_render_flag_is_in_a_named_group():
    p = _render_parser()
    titles = [g.title for g in p._action_groups]
    for t in GROUPS:
        assert t in titles
    for g in p._action_groups:
        if g.title in ("options", "optional arguments"):
            assert [a.option_strings for a in g._group_actions] == [["-h", "--help"]]


def test_help_lists_the_groups_in_order():
    text = _render_parser().format_help()
    at = [text.index(f"\n{t}:\n") for t in GROUPS]
    assert at == sorted(at)
    for flag in ("--accel", "--checkpoint", "--frames", "--stats", "--spp", "--shadow-bias"):
        assert flag in text
