"""One declaration per setting: docs/settings.md is written from the config dataclasses'
field declarations, and the one check holds every value to them."""

import dataclasses

import pytest

from agents import settings_page
from leg_env.env_config import ControllerConfig, EnvConfig, load_env_config
from leg_env.hardware.config import RIG_FILES, RigConfig, load_rig_config
from leg_env.settings import Range, check_settings, declared, setting
from planners.miqcp.config import PlannerConfig, load_planner_config


def test_committed_page_is_the_generators_output():
    assert settings_page.PAGE.read_text() == settings_page.render(), (
        "docs/settings.md is stale: run python -m agents.settings_page"
    )
    assert settings_page.main(["--check"]) == 0


def _classes(cls):
    yield cls
    for f in dataclasses.fields(cls):
        sub = settings_page._dataclass(cls, f)
        if sub is not None:
            yield from _classes(sub)


@pytest.mark.parametrize("root", [PlannerConfig, EnvConfig, RigConfig])
def test_every_key_is_declared_with_a_meaning_and_on_the_page(root):
    page = settings_page.render()
    for cls in _classes(root):
        for f in declared(cls):
            assert f.metadata["doc"].strip(), f"{cls.__name__}.{f.name} has no meaning"
        assert cls.__doc__ and cls.__doc__.strip()
    for f in declared(PlannerConfig):
        assert f"| `{f.name}` |" in page
    for f in declared(ControllerConfig):
        assert f"| `controller.{f.name}` |" in page


def test_the_rig_files_hold_every_section_once():
    sections = [name for names in RIG_FILES.values() for name in names]
    assert sorted(sections) == sorted(f.name for f in dataclasses.fields(RigConfig))


@pytest.mark.parametrize(
    ("text", "inside", "outside"),
    [
        (">= 1", [1, 5.5], [0.99]),
        ("> 0", [1e-9], [0.0, -1.0]),
        ("[0, 1)", [0.0, 0.5], [1.0, -0.1]),
        ("(0, 0.01]", [0.01], [0.0, 0.011]),
        ("<= 3", [3, -4], [3.01]),
    ],
)
def test_a_range_holds_what_its_text_says(text, inside, outside):
    span = Range.parse(text)
    assert all(span.holds(v) for v in inside)
    assert not any(span.holds(v) for v in outside)


def test_a_range_of_no_known_form_is_refused():
    with pytest.raises(ValueError, match=r"range '1 to 2': expected"):
        Range.parse("1 to 2")


@dataclasses.dataclass(frozen=True)
class _Example:
    size: int = setting("A size.", range=">= 1", most=8)
    share: float = setting("A share.", unit="s", range="(0, 1)")
    span: tuple[float, float] = setting("A span.", unit="m", ordered=True)
    kind: str = setting("A kind.", choices=("a", "b"))
    gain: float | None = setting("A gain.", unit="N/m", range="> 0", default=None)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"size": 0}, "x.size must be >= 1, found 0"),
        ({"size": 9}, "x.size must be <= 8, found 9"),
        ({"share": 1.0}, r"x.share must be in (0, 1) s, found 1.0"),
        ({"share": float("nan")}, "x.share must be finite, found nan"),
        ({"span": (2.0, 1.0)}, "x.span needs lower < upper, found [2.0, 1.0]"),
        ({"kind": "c"}, "x.kind must be one of ['a', 'b'], found 'c'"),
        ({"gain": -1.0}, "x.gain must be > 0 N/m or null, found -1.0"),
    ],
)
def test_the_check_names_the_field_and_the_value(change, message):
    good = {"size": 2, "share": 0.5, "span": (0.0, 1.0), "kind": "a"}
    check_settings(_Example(**good), "x.")
    check_settings(_Example(**good, gain=None), "x.")
    with pytest.raises(ValueError) as err:
        check_settings(_Example(**{**good, **change}), "x.")
    assert str(err.value) == message


def test_a_field_without_a_declaration_is_refused():
    @dataclasses.dataclass(frozen=True)
    class Bare:
        n: int

    with pytest.raises(TypeError, match=r"Bare.n is not declared with setting\(\)"):
        check_settings(Bare(1))


@pytest.mark.parametrize(
    ("load", "message"),
    [
        (lambda: load_planner_config(overrides={"n_t": 1}), "n_t must be >= 2, found 1"),
        (
            lambda: load_planner_config(overrides={"clearance_fractions": [0.5, 1.2]}),
            r"clearance_fractions must be in (0, 1), found [0.5, 1.2]",
        ),
        (lambda: load_planner_config(overrides={"solver": "glpk"}), "solver must be one of"),
        (lambda: load_env_config(render_width=8), "render_width must be >= 16 px, found 8"),
        (lambda: load_rig_config(sensors={"joint_encoder_bits": 40}),
         "sensors.joint_encoder_bits must be in [8, 32] bits, found 40"),
        (lambda: load_rig_config(safety={"boom_yaw_deg": [10.0, -10.0]}),
         "safety.boom_yaw_deg needs lower < upper, found [10.0, -10.0]"),
    ],
)  # fmt: skip
def test_the_three_config_files_share_the_check(load, message):
    with pytest.raises(ValueError) as err:
        load()
    assert message in str(err.value)


def test_the_rig_is_three_files_and_an_unknown_section_names_its_file(tmp_path):
    bundled = load_rig_config()
    assert bundled.boom.tube_mass > 0 and bundled.link.port > 0 and bundled.sensors is not None
    for stem in RIG_FILES:
        text = (settings_page.PAGE.parents[1] / "configs" / "rig" / f"{stem}.yaml").read_text()
        (tmp_path / f"{stem}.yaml").write_text(text)
    assert load_rig_config(tmp_path) == bundled
    (tmp_path / "driver.yaml").write_text((tmp_path / "driver.yaml").read_text() + "sensors: {}\n")
    with pytest.raises(ValueError, match=r"driver.yaml: unknown key\(s\) \['sensors'\]"):
        load_rig_config(tmp_path)
    with pytest.raises(ValueError, match=r"rig override\(s\) \['nowhere'\]: unknown"):
        load_rig_config(None, nowhere={})


def test_the_boom_s_added_mass_is_the_description_s_not_the_emulator_s(tmp_path):
    """RigIO lumps robot mass + boom.added_mass: from rig.yaml's masses (what an operator
    declares); the emulator's physics (emulator.yaml) does not enter it."""
    bundled = load_rig_config()
    b = bundled.boom
    assert b.added_mass == pytest.approx(
        (b.tube_mass * b.radius**2 / 3 + b.counterweight_mass * b.counterweight_arm**2)
        / b.radius**2
    )
    frictionless = load_rig_config(
        None, boom_physics={"yaw_damping": 0.0, "yaw_friction": 0.0, "mount_stiffness": None}
    )
    assert frictionless.boom.added_mass == b.added_mass
    heavier = load_rig_config(None, boom={"counterweight_mass": 2 * b.counterweight_mass})
    assert heavier.boom.added_mass > b.added_mass
