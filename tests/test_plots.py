"""`gaitlab plot`: figures and the summary from a tiny real run and a tiny hand-made study."""

import io
import shutil

import imageio.v3 as iio
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from gaitlab import plots, render
from gaitlab.cli import app
from gaitlab.config import compose, load, save
from gaitlab.errors import RunFolderError
from gaitlab.evaluate import evaluate
from gaitlab.runs import RunPaths

FIGURES = ("reference_curves", "learning_curves", "ppo_statistics", "pelvis_paths", "foot_heights")
EVERY_FILE = {f"{figure}.{ext}" for figure in FIGURES for ext in ("png", "pdf")} | {"summary.md", "summary.csv"}
QUICK_EVAL = ["task.episode_steps=12"]


def _variant(source, folder, overrides):
    """A copy of a run whose config.yaml has `overrides` (GROUP=OPTION or KEY=VALUE) applied."""
    run = RunPaths(shutil.copytree(source, folder))
    save(load(run.config, overrides, allow_groups=True), run.config)
    return run.root


@pytest.fixture
def tiny_study(trained_run, tmp_path):
    """A study folder: paper style at seeds 0 and 1, higher clearance at seed 0, all evaluated."""
    study = tmp_path / "style-clearance-20261214-120000"
    study.mkdir()
    (study / "study.yaml").write_text("description: tiny\n")
    variants = {"paper-seed0": [], "paper-seed1": ["train.seed=1"], "clearance_0.20-seed0": ["style=clearance_0.20"]}
    for name, overrides in variants.items():
        variant = _variant(trained_run, study / name, overrides)
        evaluate(variant, episodes=1, overrides=QUICK_EVAL, out=variant / "eval")
    return study


def test_plot_of_an_evaluated_run_writes_every_figure(tiny_run):
    evaluate(tiny_run, episodes=2, overrides=QUICK_EVAL, out=tiny_run / "eval")
    files = plots.plot_path(tiny_run)
    assert {f.name for f in files} == EVERY_FILE
    assert all(f.parent == tiny_run / "plots" and f.stat().st_size > 0 for f in files)
    image = iio.imread(tiny_run / "plots" / "learning_curves.png")
    assert image.shape[0] > 300 and image.shape[1] > 1000 and image.std() > 0
    summary = pd.read_csv(tiny_run / "plots" / "summary.csv")
    assert len(summary) == 1 and summary.eval_episodes[0] == 2 and summary.clearance_target[0] == 0.12


def test_plot_of_a_study_groups_seeds_and_names_what_differs(tiny_study, tmp_path):
    out = tmp_path / "figures"
    files = plots.plot_path(tiny_study, out)
    assert {f.name for f in files} == EVERY_FILE and {f.parent for f in files} == {out}
    summary = pd.read_csv(out / "summary.csv")
    assert sorted(summary.run) == ["clearance_0.20-seed0", "paper-seed0", "paper-seed1"]
    assert dict(zip(summary.run, summary.comparison)) == {
        "clearance_0.20-seed0": "clearance_0.20", "paper-seed0": "paper", "paper-seed1": "paper"}
    assert set(summary.clearance_target) == {0.12, 0.20}
    assert "| paper-seed1 | paper | 1 |" in (out / "summary.md").read_text()

    runs = [plots.load_run(paths) for paths in plots.find_runs(tiny_study)]
    groups = plots.comparisons(runs)
    assert [(g.label, [r.seed for r in g.runs]) for g in groups] == [("clearance_0.20", [0]), ("paper", [0, 1])]
    curves, colors = plots.curves_by_legend(groups, plots.default_colors([g.label for g in groups]), lambda r: r.episodes,
                                  lambda frame: not frame.empty)
    fig = plots.learning_curves_figure(curves, "t", colors)
    assert [line.get_label() for line in fig.axes[0].lines] == ["clearance_0.20", "paper (2 seeds)"]
    assert "Fig. 8" in plots.foot_heights_title([g.config for g in groups])
    fig = plots.foot_heights_figure({g.label: g.evaluation() for g in groups}, "t")
    assert len(fig.axes) == 3  # (a), (b) and height against vertical velocity


def test_foot_heights_show_two_strides_of_the_longest_period_on_one_height_scale_in_rows_of_four():
    time = 0.03 * np.arange(1, 301)

    def episode(period, peak):
        height = np.maximum(0.0, peak * np.sin(2 * np.pi * time / period))
        # the feet follow their references at 0.9 of their height, so a reference drawn for a foot shows
        return pd.DataFrame({"t": time, "h_ref_left": height, "h_ref_right": height[::-1], "h_foot_left": 0.9 * height,
                             "h_foot_right": 0.9 * height[::-1], "v_foot_left": 0.0, "style_period": period})

    episodes = {f"style {k}": episode(period, 0.1 + 0.02 * k) for k, period in enumerate((0.72, 0.84, 0.96, 0.84, 0.84))}
    fig = plots.foot_heights_figure(episodes, "t")
    visible = [ax for ax in fig.axes if ax.axison]
    assert len(fig.axes) == 8 and len(visible) == 6  # 5 styles and the phase panel in 2 rows of 4
    heights = visible[:5]
    assert len({ax.get_ylim() for ax in heights}) == 1  # one height scale
    for ax, drawn in zip(heights, episodes.values()):
        shown = ax.lines[0].get_xdata()
        assert shown[0] > 2.0 and shown[-1] - shown[0] == pytest.approx(2 * 0.96, abs=0.031)
        window = drawn[drawn.t.isin(shown)]
        for line, column in zip(ax.lines, ("h_ref_left", "h_foot_left", "h_ref_right", "h_foot_right")):
            np.testing.assert_array_equal(line.get_ydata(), window[column])


def test_a_reference_panel_with_a_long_label_keeps_its_title_inside_the_figure():
    label = "robot=unitree_h1, command.vx=0.5628, style.clearance=0.1056, style.period=0.788, train.seed=0"
    fig = plots.reference_figure({label: compose(["robot=unitree_h1"]).style})
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()  # lays the figure out as saving it does
    title, figure = fig.axes[0].title.get_window_extent(), fig.bbox
    assert figure.x0 <= title.x0 and title.x1 <= figure.x1


def test_a_folder_of_a_study_and_loose_runs_plots_each_set(tiny_study, tiny_run, tmp_path, capsys):
    folder = tmp_path / "runs"  # holds tiny_run already
    shutil.move(tiny_study, folder / tiny_study.name)
    empty = RunPaths(folder / "just-started")
    empty.root.mkdir()
    shutil.copy(tiny_run / "config.yaml", empty.config)
    files = plots.plot_path(folder)
    assert {f.relative_to(folder / "plots").parts[0] for f in files} == {tiny_study.name, *EVERY_FILE - {
        "pelvis_paths.png", "pelvis_paths.pdf", "foot_heights.png", "foot_heights.pdf"}}
    warning = capsys.readouterr().err
    assert warning.count("\n") == 1 and "skipping" in warning and "just-started" in warning
    with pytest.raises(RunFolderError, match="none of its runs could be read"):  # only unreadable runs: an error
        plots.plot_path(empty.root, tmp_path / "nothing")


def test_a_run_with_a_torn_log_and_no_evaluation_is_plotted_as_far_as_it_goes(tiny_run, tmp_path):
    with RunPaths(tiny_run).episodes.open("a") as log:
        log.write("99999,1.0,12")  # torn last line: a kill mid-write
    files = plots.plot_path(tiny_run, tmp_path / "out")
    assert {f.name for f in files} == EVERY_FILE - {"pelvis_paths.png", "pelvis_paths.pdf", "foot_heights.png",
                                                    "foot_heights.pdf"}


def test_a_foreign_progress_log_leaves_out_only_the_ppo_statistics(tiny_run, tmp_path, capsys):
    RunPaths(tiny_run).progress.write_text("step,loss\n1,0.5\n")
    files = plots.plot_path(tiny_run, tmp_path / "out")
    assert "ppo_statistics.png" not in {f.name for f in files} and "learning_curves.png" in {f.name for f in files}
    warning = capsys.readouterr().err
    assert warning.count("\n") == 1 and "PPO statistics left out" in warning and "time/total_timesteps" in warning


def test_a_run_with_no_update_logged_yet_has_no_ppo_statistics(tiny_run, tmp_path, capsys):
    RunPaths(tiny_run).progress.write_text("time/total_timesteps,train/approx_kl,train/std\n4096,,\n")
    files = {f.name for f in plots.plot_path(tiny_run, tmp_path / "out")}
    assert "ppo_statistics.png" not in files and "learning_curves.png" in files
    assert capsys.readouterr().err == ""


def test_ppo_statistics_with_no_positive_value_stay_on_a_linear_axis():
    updates = pd.DataFrame({"timesteps": [4096.0, 8192.0], "train/approx_kl": [0.0, 0.0]})
    fig = plots.ppo_statistics_figure({"paper": [updates]}, "t")
    fig.savefig(io.BytesIO(), format="png")
    assert fig.axes[0].get_yscale() == "linear"


def test_missing_or_empty_paths_are_one_line_errors(tmp_path):
    with pytest.raises(RunFolderError, match="no such run or study folder"):
        plots.plot_path(tmp_path / "nowhere")
    with pytest.raises(RunFolderError, match="no gaitlab runs in it"):
        plots.plot_path(tmp_path)
    result = CliRunner().invoke(app, ["plot", str(tmp_path / "nowhere")])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1


def test_cli_plot_prints_the_folder_it_wrote(tiny_run, tmp_path):
    result = CliRunner().invoke(app, ["plot", str(tiny_run), "--out", str(tmp_path / "figs")])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(tmp_path / "figs")


def _configs(*overrides):
    return [compose(list(o)) for o in overrides]


def test_labels_name_the_group_option_or_the_key_that_differs():
    assert plots.comparison_labels(_configs(["command=forward"], ["command=lateral", "train.seed=3"])) == [
        "forward", "lateral"]
    assert plots.comparison_labels(_configs([], ["style.clearance=0.16"])) == [
        "style.clearance=0.12", "style.clearance=0.16"]
    assert plots.comparison_labels(_configs([], ["train.seed=1"])) == ["paper, forward, none"] * 2


def test_titles_follow_the_paper_figure_of_the_comparison():
    assert plots.learning_title(_configs(["ablation=none"], ["ablation=unnormalized"])) == \
        "Learning curves for ablation studies of normalization (Fig. 11)"
    assert "studies of imitation and normalization" in plots.learning_title(
        _configs(["ablation=none"], ["ablation=no_imitation"], ["ablation=unnormalized"]))
    assert plots.learning_title(_configs(["command=forward"], ["command=lateral"])) == \
        "Learning curves for different velocity commands (Fig. 4)"
    assert plots.learning_title(_configs([], ["style=clearance_0.20"], ["command=lateral"])) == \
        "Learning curves for different styles and velocity commands (Fig. 4)"
    assert "Fig. 9" in plots.foot_heights_title(_configs([], ["style=double_support_0.3"]))
    assert "Fig. 10" in plots.foot_heights_title(_configs([], ["style=period_0.72"]))


def test_seeds_are_averaged_with_a_band_spanning_them():
    x = np.arange(1, 101) * 100.0
    seeds = [pd.DataFrame({"timesteps": x, "survival_steps": value}) for value in (10.0, 30.0)]
    _, line, low, high = plots.smoothed_curve(seeds, "survival_steps")
    np.testing.assert_allclose([line.min(), line.max(), low.min(), high.max()], [20, 20, 10, 30])
    # One seed: the band is the spread of its raw values, the line their EMA.
    alternating = pd.DataFrame({"timesteps": x, "survival_steps": np.tile([0.0, 40.0], 50)})
    _, line, low, high = plots.smoothed_curve([alternating], "survival_steps")
    assert 10 < line[-1] < 30 and low[50] == 0 and high[50] == 40


def test_path_marks_fall_every_1_8_s():
    time = 0.03 * np.arange(1, 201)
    np.testing.assert_allclose(time[plots.mark_indices(time, 1.8)], [1.8, 3.6, 5.4])


def test_ppo_statistics_follow_progress_csv_per_update():
    updates = pd.DataFrame({"timesteps": np.arange(1, 201) * 4096.0, "train/approx_kl": np.full(200, 0.5),
                            "train/clip_fraction": np.linspace(0.1, 0.8, 200), "train/std": np.full(200, 0.07),
                            "train/learning_rate": np.full(200, 3e-4)})
    fig = plots.ppo_statistics_figure({"paper": [updates]}, "t")
    kl, clipped, std, rate = (ax.get_lines()[0].get_ydata() for ax in fig.axes)
    np.testing.assert_allclose(kl, 0.5)
    np.testing.assert_allclose(std, 0.07)
    assert clipped[0] < 0.2 and clipped[-1] > 0.7 and np.all(np.diff(clipped) > 0)
    assert [ax.get_yscale() for ax in fig.axes] == ["log", "linear", "log", "log"]


def test_a_policy_folder_without_status_counts_its_samples_from_its_episodes(tiny_run, tmp_path):
    run = RunPaths(tiny_run)
    run.status.unlink()  # a shipped policy: model, config and episodes only
    plots.plot_path(tiny_run, tmp_path / "out")
    summary = pd.read_csv(tmp_path / "out" / "summary.csv")
    assert summary.samples[0] == pd.read_csv(run.episodes).timesteps.max()
    assert summary.state[0] == "policy"


def test_shipped_policies_are_labelled_by_their_folders(trained_run, tmp_path):
    policies = tmp_path / "policies"
    for name, overrides in (("slow-steps", ["style.period=0.96"]), ("high-steps", ["style.clearance=0.2", "ppo.learning_rate=5e-5"])):
        RunPaths(_variant(trained_run, policies / name, overrides)).status.unlink()
    runs = [plots.load_run(paths) for paths in plots.find_runs(policies)]
    assert [group.label for group in plots.comparisons(runs)] == ["high-steps", "slow-steps"]


def test_a_figure_named_after_a_run_with_dots_keeps_its_whole_name(tmp_path):
    snapshot = tmp_path / "snapshot.png"
    iio.imwrite(snapshot, np.zeros((8, 12, 3), dtype=np.uint8))
    stem = tmp_path / "style_map_range-range-none-seed0-period0.84"  # such names come from style.period=0.84
    written = render.save_snapshot_strip([snapshot, snapshot], ["a", "b"], stem)
    assert sorted(path.name for path in written) == [f"{stem.name}.pdf", f"{stem.name}.png"]
    assert all(path.is_file() for path in written)


def test_a_legend_counts_seeds_only_where_they_differ():
    assert plots.legend_label("clearance_0.20", [0, 0]) == "clearance_0.20 (2 runs)"
    assert plots.legend_label("clearance_0.20", [0, 1, 2]) == "clearance_0.20 (3 seeds)"
    assert plots.legend_label("clearance_0.20", [3]) == "clearance_0.20"


def test_an_evaluation_panel_with_nothing_measured_is_left_out():
    fallen = pd.DataFrame({"timesteps": [256, 512], "wall_s": [1.0, 2.0], "walks": [0, 0],
                           "survival_steps": [30.0, 41.0], "velocity_error": [float("nan")] * 2})
    fig = plots.evaluations_figure({"none": [fallen]}, 600)
    assert [ax.get_ylabel() for ax in fig.axes] == ["evaluation survival steps (mean)"] * 2
    measured = fallen.assign(velocity_error=[0.3, 0.2])
    assert len(plots.evaluations_figure({"none": [fallen], "unnormalized": [measured]}, 600).axes) == 4


def test_the_summary_names_the_runs_that_have_not_walked_yet():
    table = pd.DataFrame([{column: None for column in plots.STYLE_SUMMARY_COLUMNS}] * 2)
    table["run"] = ["walking", "falling"]
    table["walks_at_end"] = [True, False]
    table["samples_to_walk"] = [2097152.0, float("nan")]
    assert "No evaluation during training has walked yet: falling." in plots.summary_markdown(table)


def test_a_run_with_a_torn_status_is_loaded_from_its_logs_and_says_so(tiny_run, capsys):
    RunPaths(tiny_run).status.write_text('{"state": "compl')
    run = plots.load_run(RunPaths(tiny_run))
    assert run.state == "" and run.samples == pd.read_csv(RunPaths(tiny_run).episodes).timesteps.max()
    assert "status.json: unreadable" in capsys.readouterr().err
