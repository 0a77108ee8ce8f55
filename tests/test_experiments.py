"""The paper's three experiments (Figs. 4-7) in quick mode: their metrics land where the controller and
subtask issues require, and their figures exist with the listed panels."""

import numpy as np
import pytest
from matplotlib.image import AxesImage
from PIL import Image

from justin_viser.experiments import push, step, trajectory
from justin_viser.experiments.__main__ import main, parse
from justin_viser.experiments.common import PANELS_KEY
from justin_viser.experiments.metrics import overshoot_percent, settling_time, time_to_fraction
from justin_viser.experiments.snapshots import render

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("experiments")


@pytest.fixture(scope="module")
def results(out):
    return main(["--all", "--quick", "--out", str(out)])


def test_step_response_is_in_range(results):
    m = results["step"].metrics
    assert 0.1 <= m["time_constant_s"] <= 0.5
    assert m["overshoot_percent"] < 25.0
    assert m["steady_state_error_mm"] < 5.0
    assert m["cross_axis_y_max_mm"] < 20.0 and m["cross_axis_z_max_mm"] < 20.0  # marginal, as in the paper
    assert m["base_travel_x_m"] > 0.01  # the admittance takes part


def test_trajectory_returns_while_the_configuration_does_not(results):
    m = results["trajectory"].metrics
    assert m["return_error_mm"] < 5.0
    assert m["forward_error_mm"] < 20.0
    assert m["joint_difference_max_deg"] > 5.0
    assert m["peak_addend_cart"] > 0.0 and m["peak_addend_null"] > 0.0


def test_pushes_deflect_and_settle_within_3_s(results):
    m = results["push"].metrics
    for k in (1, 2):
        assert m[f"push{k}_peak_deviation_mm"] > 20.0
        assert m[f"push{k}_settling_time_s"] <= 3.0  # nan (never settled) fails too
    assert m["final_error_mm"] < 5.0


@pytest.mark.parametrize("name", ["step", "trajectory", "push"])
def test_each_experiment_reports_its_energy_balance(results, name):
    m = results[name].metrics
    balance = [m[f"energy_{k}_J"] for k in ("storage", "injected_external", "injected_targets", "dissipated")]
    assert np.isfinite(balance + [m["energy_null_space_J"], m["energy_residual_J"]]).all()
    put_in = m["energy_injected_external_J"] + m["energy_injected_targets_J"]
    assert put_in > 1.0 and m["energy_dissipated_J"] > 0.5 * put_in  # a step, a trajectory, pushes: then at rest


@pytest.mark.parametrize(
    "name, stem, panels",
    [
        ("step", "step", step.PANELS),
        ("trajectory", "trajectory", trajectory.PANELS),
        ("trajectory", "trajectory_snapshots", trajectory.SNAPSHOT_PANELS),
        ("push", "push", push.PANELS),
    ],
)
def test_figures_have_their_panels(results, out, name, stem, panels):
    figure = results[name].figures[stem]
    assert [ax.get_title(loc="left") for ax in figure.axes] == list(panels)
    path = out / f"{stem}.png"
    assert path in results[name].files
    assert path.read_bytes()[:8] == PNG_SIGNATURE and path.stat().st_size > 10_000
    with Image.open(path) as image:
        assert image.text[PANELS_KEY].split("; ") == list(panels)
        assert np.asarray(image.convert("L")).std() > 5.0  # not a blank canvas


def test_snapshots_show_three_configurations(results):
    result = results["trajectory"]
    if any(note.startswith("no snapshots") for note in result.notes):
        pytest.skip(f"no offscreen OpenGL here: {result.notes}")
    figure = result.figures["trajectory_snapshots"]
    images = [a.get_array() for ax in figure.axes[:3] for a in ax.get_children() if isinstance(a, AxesImage)]
    assert len(images) == 3
    assert all(np.asarray(i).std() > 5.0 for i in images)
    assert not np.array_equal(images[0], images[2])  # the end configuration differs from the start


def test_csv_logs_hold_every_cycle(results, out):
    with open(out / "step.csv") as f:
        header = f.readline().strip().split(",")
        rows = sum(1 for _ in f)
    assert header[:4] == ["time", "tcp_position_right_x", "tcp_position_right_y", "tcp_position_right_z"]
    assert "base_velocity_vtheta" in header
    config = step.StepConfig.quick()
    assert rows == round((config.settle_s + config.watch_s) * 1000)
    joints = (out / "trajectory_joints.csv").read_text().splitlines()
    assert joints[0] == "joint,start,middle,end,end_minus_start" and len(joints) == 1 + 3 + 3 + 14


def test_without_opengl_snapshots_say_why(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "no-such-backend")
    snapshots = render([np.zeros(1)])
    assert not snapshots.images and snapshots.message.startswith("no snapshots")


def test_response_metrics():
    t = np.linspace(0.0, 3.0, 3001)
    first_order = 1.0 - np.exp(-t / 0.28)
    assert time_to_fraction(t, first_order, 1.0 - np.exp(-1.0)) == pytest.approx(0.28, abs=1e-3)
    assert np.isnan(time_to_fraction(t, 0.5 * first_order, 0.63))
    assert overshoot_percent(np.array([0.0, 1.1, 1.0])) == pytest.approx(10.0)
    assert overshoot_percent(first_order) == 0.0
    decay = 0.1 * np.exp(-t)
    assert settling_time(t, decay, 0.01) == pytest.approx(np.log(10.0), abs=2e-3)
    assert np.isnan(settling_time(t, np.ones_like(t), 0.01))


@pytest.mark.parametrize("argv", [[], ["step", "--all"], ["nonsense"]])
def test_command_line_wants_one_experiment_or_all(argv):
    with pytest.raises(SystemExit):
        parse(argv)
