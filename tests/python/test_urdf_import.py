"""What the URDF import says: the chain it picks, its refusals in words (a .xacro file, a mimic joint,
a gripper's fingers, a linear track, five or seven joints), numbers to 6 significant digits, the
third-party log lines kept off stderr, and the URDF given as a string."""

import logging
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import bezga

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"

# A spherical-wrist arm that imports (the KR 6-like chain of tests/cpp/test_robots.cpp's kGood).
GOOD = [
    ("j1", "revolute", "0 0 0.4", "0 0 1"),
    ("j2", "revolute", "0.025 0 0", "0 1 0"),
    ("j3", "revolute", "0.315 0 0", "0 1 0"),
    ("j4", "revolute", "0 0 0.035", "1 0 0"),
    ("j5", "revolute", "0.365 0 0", "0 1 0"),
    ("j6", "revolute", "0.08 0 0", "1 0 0"),
]


def joint(name, kind, xyz, axis, parent, child, extra=""):
    limit = '<limit lower="-3" upper="3" effort="0" velocity="2"/>' if kind != "fixed" else ""
    return (
        f'  <joint name="{name}" type="{kind}"><origin xyz="{xyz}" rpy="0 0 0"/>'
        f'<parent link="{parent}"/><child link="{child}"/><axis xyz="{axis}"/>{limit}{extra}</joint>\n'
    )


def urdf(joints=GOOD, first="base_link", extra_links=(), extra_joints="", base_inertia=False, mimic=None):
    """A chain first -> l1 -> ... with the given joints, more links and joints after it; mimic: {joint: leader}."""
    mimic = mimic or {}
    inertia = (
        '<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
        if base_inertia
        else ""
    )
    links = [first] + [f"l{i + 1}" for i in range(len(joints))] + list(extra_links)
    text = '<?xml version="1.0"?>\n<robot name="test">\n'
    text += "".join(f'  <link name="{n}">{inertia if n == first else ""}</link>\n' for n in links)
    for i, (name, kind, xyz, axis) in enumerate(joints):
        follows = f'<mimic joint="{mimic[name]}" multiplier="1" offset="0"/>' if name in mimic else ""
        text += joint(name, kind, xyz, axis, first if i == 0 else f"l{i}", f"l{i + 1}", follows)
    return text + extra_joints + "</robot>\n"


def refusal(tmp_path, text, name="arm.urdf", **options):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as info:
        bezga.Robot.from_urdf(path, **options)
    message = str(info.value)
    assert str(path) in message, message
    return message.replace(str(path), "<file>")


def test_the_good_chain_imports_from_a_file_and_from_a_string(tmp_path):
    path = tmp_path / "good.urdf"
    path.write_text(urdf(), encoding="utf-8")
    from_file, from_text = bezga.Robot.from_urdf(path), bezga.Robot.from_urdf_string(urdf())
    for name in ("alpha", "a", "d", "offset", "lower", "upper"):
        assert np.array_equal(getattr(from_file, name), getattr(from_text, name)), name
    q = [0.1, -0.4, 0.3, 0.2, 0.5, -0.1]
    assert np.array_equal(from_file.fk(q), from_text.fk(q))


def test_a_mimic_joint_is_named_as_one(tmp_path):
    m = refusal(tmp_path, urdf(mimic={"j3": "j2"}))
    assert "joint 'j3' is revolute, a mimic joint (it follows joint 'j2' times 1 plus 0" in m, m
    assert "no angle of its own" in m, m


def hand_with_fingers():
    """A hand fixed after l6 with two prismatic fingers, the second a mimic of the first."""
    return (
        joint("hand_joint", "fixed", "0.05 0 0", "1 0 0", "l6", "hand")
        + joint("finger_left_joint", "prismatic", "0.05 0.02 0", "0 1 0", "hand", "finger_left")
        + joint("finger_right_joint", "prismatic", "0.05 -0.02 0", "0 -1 0", "hand", "finger_right").replace(
            "</joint>", '<mimic joint="finger_left_joint"/></joint>'
        )
    )


def test_a_grippers_fingers_after_the_flange_suggest_tip_link(tmp_path):
    text = urdf(extra_links=("hand", "finger_left", "finger_right"), extra_joints=hand_with_fingers())
    m = refusal(tmp_path, text)
    assert re.search(r"joint 'finger_(left|right)_joint' is prismatic \(it slides\)", m), m
    assert "after the arm's last revolute joint 'j6': a gripper's finger?" in m, m
    assert "name the arm's last link with tip_link (tip_link = 'hand')" in m, m
    assert bezga.Robot.from_urdf(tmp_path / "arm.urdf", tip_link="hand").name == "test"  # the suggestion works


def test_a_mimic_finger_says_it_is_a_mimic_joint(tmp_path):
    text = urdf(extra_links=("hand", "finger_left", "finger_right"), extra_joints=hand_with_fingers())
    m = refusal(tmp_path, text, tip_link="finger_right")
    assert (
        "joint 'finger_right_joint' is prismatic (it slides), a mimic joint (it follows joint 'finger_left_joint'" in m
    )
    assert "tip_link = 'hand'" in m, m


def test_a_linear_track_before_the_arm_suggests_base_link(tmp_path):
    text = urdf(
        first="carriage",
        extra_links=("rail",),
        extra_joints=joint("track", "prismatic", "0 0 0.1", "1 0 0", "rail", "carriage"),
    )
    m = refusal(tmp_path, text)
    assert "joint 'track' is prismatic (it slides), before the arm's revolute joints: a linear track" in m, m
    assert "name the arm's first link with base_link (base_link = 'carriage')" in m, m
    assert bezga.Robot.from_urdf(tmp_path / "arm.urdf", base_link="carriage").name == "test"


def test_a_five_axis_arm_says_it_has_five_joints(tmp_path):
    m = refusal(tmp_path, urdf(GOOD[:5]))
    assert "the chain 'base_link' -> 'l5' has 5 moving joints (j1, j2, j3, j4, j5): a five-axis arm" in m, m


def test_the_panda_picks_its_real_end_and_says_it_has_seven_joints():
    path = EXAMPLES / "non-spherical" / "panda.urdf"
    with pytest.raises(ValueError) as info:
        bezga.Robot.from_urdf(path)
    m = str(info.value)
    joints = ", ".join(f"panda_joint{i}" for i in range(1, 8))
    assert f"the chain 'panda_link0' -> 'panda_link8' has 7 moving joints ({joints})" in m, m
    assert "a seven-joint (redundant) arm" in m, m
    assert "read it with bezga.RedundantRobot.from_urdf" in m, m
    assert "panda_link6_sc" not in m, m


def significant_digits(number: str) -> int:
    mantissa = re.split(r"[eE]", number)[0].replace("-", "").replace(".", "").lstrip("0")
    return len(mantissa)


def numbers_in(message: str) -> list[str]:
    return re.findall(r"-?\d+\.\d+(?:e[-+]?\d+)?|-?\d+e[-+]?\d+", message)


def test_numbers_in_the_family_refusals_have_at_most_six_significant_digits(tmp_path):
    tilted = [list(j) for j in GOOD]
    tilted[2][3] = "0 1 0.1"  # axes 2 and 3 about 0.0997 rad from parallel
    m = refusal(tmp_path, urdf([tuple(j) for j in tilted]))
    assert "axes 2 and 3 ('j2', 'j3') are 0.0996687 rad from parallel" in m, m
    offset = [list(j) for j in GOOD]
    offset[5][2] = "0.08 0 0.0123456789"  # axis 6 off the wrist centre, missing axis 5 (else the 1-D search's)
    m = refusal(tmp_path, urdf([tuple(j) for j in offset]))
    assert "miss each other by 0.0123457 m" in m, m
    for text in (m,):
        assert all(significant_digits(n) <= 6 for n in numbers_in(text)), text


def test_user_values_in_import_messages_are_printed_as_given(tmp_path):
    text = urdf().replace(
        '<link name="l3"></link>',
        '<link name="l3"><collision><geometry><box size="0.1 -0.3 0.2"/></geometry></collision></link>',
    )
    m = refusal(tmp_path, text)
    assert "link 'l3': collision box size must be finite, at least 0 and at most 10000 m in magnitude, got -0.3" in m, m
    m = refusal(tmp_path, urdf().replace('lower="-3" upper="3"', 'lower="2.1" upper="1.7"', 1))
    assert "joint 1 ('j1'): limit lower = 2.1 is above upper = 1.7" in m, m


def test_third_party_log_lines_stay_off_stderr_and_go_to_the_logger(tmp_path, capfd, caplog):
    path = tmp_path / "inertia.urdf"  # kdl_parser warns about a root link with an inertia
    path.write_text(urdf(base_inertia=True), encoding="utf-8")
    capfd.readouterr()
    with caplog.at_level(logging.INFO, logger="bezga.urdf"):
        bezga.Robot.from_urdf(path)
    out, err = capfd.readouterr()  # the file descriptors, not only sys.stdout and sys.stderr
    assert (out, err) == ("", "")
    lines = [r.getMessage() for r in caplog.records if r.name == "bezga.urdf"]
    assert any(line.startswith("kdl_parser: The root link base_link has an inertia") for line in lines), lines


def test_the_log_lines_are_silent_without_logging_set_up(tmp_path):
    import subprocess

    path = tmp_path / "inertia.urdf"
    path.write_text(urdf(base_inertia=True), encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-c", f"import bezga; bezga.Robot.from_urdf({str(path)!r}); print('ok')"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert (run.returncode, run.stdout, run.stderr) == (0, "ok\n", "")


def test_a_urdf_string_is_checked_as_a_file_is(tmp_path):
    with pytest.raises(ValueError, match=r"^URDF string:\d+: not valid XML"):
        bezga.Robot.from_urdf_string(urdf().replace("</joint>", "</joint", 1))
    with pytest.raises(ValueError, match=r"^URDF string: the chain 'base_link' -> 'l5' has 5 moving joints"):
        bezga.Robot.from_urdf_string(urdf(GOOD[:5]))
    with pytest.raises(ValueError, match=r"^URDF string: the text has \d+ bytes, more than the limit of 16777216"):
        bezga.Robot.from_urdf_string(urdf() + " " * (16 << 20))
    with pytest.raises(ValueError, match=r"^URDF string: the URDF has 1009 links, more than the limit of 1000"):
        bezga.Robot.from_urdf_string(urdf(extra_links=[f"x{i}" for i in range(1002)]))
    with pytest.raises(ValueError, match=r"base_dir: no such folder: .*nowhere"):
        bezga.Robot.from_urdf_string(urdf(), base_dir=tmp_path / "nowhere")
    with pytest.raises(TypeError, match="text must be a str"):
        bezga.Robot.from_urdf_string(b"<robot/>")  # type: ignore[arg-type]
    assert bezga.Robot.from_urdf_string(urdf(), base_dir=tmp_path, tip_link="l6").name == "test"


def test_a_xacro_file_without_the_xacro_package_says_how_to_expand_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro raises ImportError
    path = tmp_path / "arm.urdf.xacro"
    path.write_text(urdf(), encoding="utf-8")
    with pytest.raises(ValueError) as info:
        bezga.Robot.from_urdf(path)
    m = str(info.value)
    assert m.startswith(f"{path}: a xacro file, not a URDF: expand it first (`xacro {path} -o robot.urdf`"), m
    assert "pip install 'bezga[xacro]'" in m, m


KR6 = bezga.Robot.preset("kuka-kr6-r700-sixx")


def within_limits(robot, q, tolerance=1e-12):
    return np.all((q >= np.asarray(robot.lower) - tolerance) & (q <= np.asarray(robot.upper) + tolerance), axis=-1)


def in_limit_configurations(robot, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(np.asarray(robot.lower), np.asarray(robot.upper), size=(n, 6))


@pytest.mark.parametrize("one_by_one", [True, False], ids=["scalar", "batch"])
def test_ik_without_reference_hands_out_the_in_limit_equivalent(one_by_one):
    q = in_limit_configurations(KR6, 64, seed=3)
    q[:, 1] = np.linspace(-3.316, -3.2, 64)  # joint 2 below -pi: wrapped, 3.0 and more, outside [-3.316, 0.785]
    poses = KR6.fk(q)
    if one_by_one:  # one pose: the reference solve_ik; a batch: the SIMD kernel
        got = [KR6.ik(pose) for pose in poses]
        angles, valid = np.array([g[0] for g in got]), np.array([g[1] for g in got])
    else:
        angles, valid = KR6.ik(poses)
    assert valid.any(axis=1).all()
    assert within_limits(KR6, angles[valid]).all(), angles[valid][~within_limits(KR6, angles[valid])]
    for k in range(len(q)):  # the configuration itself is among the valid branches, up to whole turns
        turns = np.angle(np.exp(1j * (angles[k][valid[k]] - q[k])))
        assert np.abs(turns).max(axis=1).min() < 1e-9, k


def test_the_scalar_and_the_batch_ik_hand_out_the_same_equivalents():
    q = in_limit_configurations(KR6, 256, seed=4)
    poses = KR6.fk(q)
    batch_q, batch_valid = KR6.ik(poses)
    for k in range(0, 256, 17):
        one_q, one_valid = KR6.ik(poses[k])
        assert np.array_equal(one_valid, batch_valid[k])
        assert np.allclose(one_q[one_valid], batch_q[k][one_valid], rtol=0, atol=1e-9)


# The Yaskawa MotoMini's joints, as ros-industrial's motoman_motomini_support (motomini_macro.xacro,
# BSD) gives them: its elbow stretches at joint 3's upper limit (1.5707, 9.6e-5 rad short of pi/2).
MOTOMINI_JOINTS = [
    ("joint_1_s", "0 0 0.103", "0 0 1", -2.9670, 2.9670),
    ("joint_2_l", "0.020 0 0", "0 1 0", -1.4835, 1.5707),
    ("joint_3_u", "0 0 0.165", "0 -1 0", -0.8726, 1.5707),
    ("joint_4_r", "0.165 0 0", "-1 0 0", -2.4434, 2.4434),
    ("joint_5_b", "0 0 0", "0 -1 0", -0.5235, 3.6651),
    ("joint_6_t", "0 0 0", "0 0 1", -6.2831, 6.2831),
]


def motomini():
    links = ["base_link", "link_1_s", "link_2_l", "link_3_u", "link_4_r", "link_5_b", "link_6_t", "tool0"]
    text = '<?xml version="1.0"?>\n<robot name="motomini">\n' + "".join(f'<link name="{n}"/>\n' for n in links)
    for i, (name, xyz, axis, lower, upper) in enumerate(MOTOMINI_JOINTS):
        text += (
            f'<joint name="{name}" type="revolute"><parent link="{links[i]}"/><child link="{links[i + 1]}"/>'
            f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>'
            f'<limit lower="{lower}" upper="{upper}" effort="0.1" velocity="5"/></joint>\n'
        )
    text += (
        '<joint name="joint_6_t-tool0" type="fixed"><origin xyz="0 0 -0.040" rpy="3.141592653589793 0 0"/>'
        '<parent link="link_6_t"/><child link="tool0"/></joint>\n</robot>\n'
    )
    return bezga.Robot.from_urdf_string(text)


@pytest.mark.parametrize("one_by_one", [True, False], ids=["scalar", "batch"])
@pytest.mark.parametrize("q2", [-1.4835, 1.5707], ids=["j2-lower", "j2-upper"])
def test_joints_at_their_limits_near_the_stretched_elbow_come_back_valid(one_by_one, q2):
    robot = motomini()
    q = np.array(
        [0.3, q2, 1.5707, 0.4, 1.0, 0.2]
    )  # joints 2 and 3 exactly at limits, the elbow 9.6e-5 rad from straight
    pose = robot.fk(q)
    if one_by_one:
        angles, valid = robot.ik(pose)
    else:
        angles, valid = robot.ik(np.stack([pose] * 8))
        angles, valid = angles[5], valid[5]
    assert valid.any(), angles
    assert within_limits(robot, angles[valid]).all(), angles[valid]  # a limit passed by rounding: moved onto it
    assert np.abs(angles[valid] - q).max(axis=1).min() < 1e-9
    assert np.allclose(robot.fk(angles[valid]), pose, rtol=0, atol=1e-9)


XACRO_ARM = Path(__file__).resolve().parents[1] / "data" / "urdf" / "six-joint-arm.urdf.xacro"


def test_a_xacro_file_is_expanded_by_the_xacro_package(tmp_path):
    pytest.importorskip("xacro")  # the xacro extra; the test extras install it
    robot = bezga.Robot.from_urdf(XACRO_ARM)
    expanded = tmp_path / "arm.urdf"  # the same arm written out by hand
    expanded.write_text(urdf(), encoding="utf-8")
    by_hand = bezga.Robot.from_urdf(expanded)
    assert robot.name == "xarm"
    for name in ("alpha", "a", "d", "offset", "lower", "upper"):
        assert np.allclose(getattr(robot, name), getattr(by_hand, name), rtol=0, atol=1e-15), name
    broken = tmp_path / "broken.urdf.xacro"
    broken.write_text(XACRO_ARM.read_text(encoding="utf-8").replace("${upper}", "${no_such_property}"))
    with pytest.raises(ValueError, match=rf"^{re.escape(str(broken))}: xacro could not expand it: .*no_such_property"):
        bezga.Robot.from_urdf(broken)
    five = tmp_path / "five.urdf.xacro"  # a refusal after the expansion names the file
    text = re.sub(r'<xacro:rev n="j6"[^>]*/>', "", XACRO_ARM.read_text(encoding="utf-8"))
    five.write_text(text.replace('<link name="l6"/>', ""), encoding="utf-8")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(five))} \(expanded by xacro\): the chain .* has 5 moving"):
        bezga.Robot.from_urdf(five)


def test_bezga_plan_quiet_prints_no_third_party_line_for_a_urdf_with_a_root_inertia(tmp_path, capfd):
    from bezga.cli import main

    (tmp_path / "arm.urdf").write_text(urdf(base_inertia=True), encoding="utf-8")
    settings = (
        'orders = [2]\noutput = "out"\n[robot]\nurdf = "arm.urdf"\n'
        "[scenario]\nstart = [0.45, -0.2, 0.5]\ngoal = [0.45, 0.2, 0.5]\npoints = 40\n"
        "[ga]\npopulation = 4\ngenerations = 2\nseed = 1\n"
    )
    (tmp_path / "run.toml").write_text(settings, encoding="utf-8")
    capfd.readouterr()
    assert main(["plan", str(tmp_path / "run.toml"), "--quiet"]) == 0
    out, err = capfd.readouterr()  # the file descriptors: the C++ libraries' own writes would show here
    assert (out, err) == ("", "")
    assert (tmp_path / "out" / "summary.md").is_file()
    assert main(["plan", str(tmp_path / "run.toml")]) == 0  # without --quiet: bezga's lines, not kdl_parser's
    out, err = capfd.readouterr()
    assert "order 2:" in out and "kdl_parser" not in out + err and "inertia" not in out + err


def test_a_seven_joint_import_keeps_the_third_party_lines_off_stderr_too(capfd, caplog):
    text = (EXAMPLES / "non-spherical" / "panda.urdf").read_text(encoding="utf-8")
    inertia = '<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
    text = text.replace('<link name="panda_link0">', f'<link name="panda_link0">{inertia}', 1)
    capfd.readouterr()
    with caplog.at_level(logging.INFO, logger="bezga.urdf"):
        robot = bezga.RedundantRobot.from_urdf_string(text)
    assert robot.ik_method == "closed form: joint 7 held"
    assert capfd.readouterr() == ("", "")
    lines = [r.getMessage() for r in caplog.records if r.name == "bezga.urdf"]
    assert any(line.startswith("kdl_parser: The root link panda_link0 has an inertia") for line in lines), lines


def test_numbers_in_a_seven_joint_refusal_have_at_most_six_significant_digits(tmp_path):
    # An iiwa-like S-R-S chain whose joint 3 sits 0.0123456789 m off axis 1: the D-H table's d_2, derived.
    seven = [
        ("j1", "revolute", "0 0 0.34", "0 0 1"),
        ("j2", "revolute", "0 0 0", "0 1 0"),
        ("j3", "revolute", "0 0.0123456789 0.4", "0 0 1"),
        ("j4", "revolute", "0 0 0", "0 -1 0"),
        ("j5", "revolute", "0 0 0.4", "0 0 1"),
        ("j6", "revolute", "0 0 0", "0 1 0"),
        ("j7", "revolute", "0 0 0.126", "0 0 1"),
    ]
    path = tmp_path / "seven.urdf"
    path.write_text(urdf(seven), encoding="utf-8")
    with pytest.raises(ValueError) as info:
        bezga.RedundantRobot.from_urdf(path)
    m = str(info.value).replace(str(path), "<file>")
    assert "not an S-R-S arm (d_2 = 0.0123457 (must be 0))" in m and "not the Panda's pattern" in m, m
    assert all(significant_digits(n) <= 6 for n in numbers_in(m)), m
