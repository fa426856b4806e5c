"""`twin snapshot` renders the composed cell off-screen (EGL) into a real PNG."""

import cv2
import numpy as np

from conftest import DEFAULT
from twin.front.cli import main


def test_snapshot_overview_and_camera(tmp_path, capsys):
    out = tmp_path / "cell.png"
    assert main(["snapshot", str(DEFAULT), "-o", str(out), "--width", "320", "--height", "240"]) == 0
    image = cv2.imread(str(out))
    assert image.shape == (240, 320, 3) and image.std() > 10  # not a blank frame
    cam = tmp_path / "fork.png"
    assert main(["snapshot", str(DEFAULT), "--camera", "fixture/fork1_measure", "-o", str(cam),
                 "--width", "647", "--height", "485"]) == 0
    img = cv2.imread(str(cam), cv2.IMREAD_GRAYSCALE)
    # Looking down the fork's hole axis: the centre of the view is the dark through-hole,
    # surrounded by the lit ear.
    h, w = img.shape
    assert img[h // 2, w // 2] < 40 and np.median(img[h // 2, w // 2 + 120: w // 2 + 160]) > 60


def test_snapshot_unknown_camera_is_one_line(capsys):
    assert main(["snapshot", str(DEFAULT), "--camera", "nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown camera 'nope'" in err and "fixture/fork1_measure" in err
