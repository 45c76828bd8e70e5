"""Reading user files and checking output paths (tdsuspension._io)."""

import os
import threading

import pytest

from tdsuspension._io import (check_distinct, check_output_dir, check_output_path, read_text,
                              same_file)
from tdsuspension.errors import ParameterError
from tdsuspension.paper.parameters import VehicleParameters

LONG = "a" * 300      # longer than any file system's name limit (255 bytes on Linux and macOS)


def _read_with_deadline(path, **kwargs):
    """read_text in a thread: a read that blocks (a FIFO with no writer) fails the test
    instead of hanging it."""
    box = {}

    def target():
        try:
            box["value"] = read_text("--params", path, **kwargs)
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            box["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(300)      # a read that returns does so at once; one that blocks never does
    assert not thread.is_alive(), "read_text blocked"
    if "error" in box:
        raise box["error"]
    return box["value"]


def test_a_byte_order_mark_is_dropped(tmp_path):
    path = tmp_path / "car.toml"
    path.write_bytes(b"\xef\xbb\xbf[vehicle]\nm_s = 320.0\n")
    assert read_text("--params", path) == "[vehicle]\nm_s = 320.0\n"
    assert VehicleParameters.from_toml(path).m_s == 320.0


def test_a_bad_byte_is_located_in_the_file_with_its_mark(tmp_path):
    path = tmp_path / "car.toml"
    path.write_bytes(b"\xef\xbb\xbfm_s = 3\xff\n")
    with pytest.raises(ParameterError, match=r"not a UTF-8 text file \(byte 10: b'\\xff'\)"):
        read_text("--params", path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "car.toml"
    os.mkfifo(fifo)
    with pytest.raises(ParameterError, match=r"--params = '.*car.toml' is not allowed: it is a FIFO"):
        _read_with_deadline(fifo)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_an_endless_device_is_refused_before_it_is_read():
    with pytest.raises(ParameterError, match="'/dev/zero' is not allowed: it is a character device"):
        _read_with_deadline("/dev/zero")


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="it is a directory; give a regular file"):
        read_text("--params", tmp_path)


def test_a_file_larger_than_the_limit_is_refused(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text("# comment\n" * 120_000)          # 1.2 MB of valid TOML
    with pytest.raises(ParameterError, match="holds 1200000 bytes, more than the 1048576 allowed"):
        read_text("--params", path)
    with pytest.raises(ParameterError, match="more than the 1048576 allowed"):
        VehicleParameters.from_toml(path)
    assert read_text("--file", path, max_bytes=2_000_000).count("\n") == 120_000
    with pytest.raises(ParameterError, match="--file = .* more than the 100 allowed"):
        read_text("--file", path, max_bytes=100)


def test_a_symlink_loop_and_a_long_name_are_one_line_errors(tmp_path):
    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    with pytest.raises(ParameterError, match="--params = .* cannot read the file"):
        read_text("--params", loop)
    with pytest.raises(ParameterError, match="--params = .* cannot read the file"):
        read_text("--params", tmp_path / LONG)


def test_an_unreadable_file_is_refused(tmp_path, monkeypatch):
    # root reads every file, so the refusal of the system is stood in for (the tests run as
    # root in CI)
    import errno

    import tdsuspension._io as io_module

    path = tmp_path / "car.toml"
    path.write_text("m_s = 1\n")

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(io_module.os, "open", refuse)
    with pytest.raises(ParameterError, match=r"cannot read the file \(Permission denied\)"):
        read_text("--params", path)


@pytest.mark.parametrize("make, fragments", [
    (lambda d: d / f"{LONG}.png", ["--plot", "bytes long, more than the"]),
    (lambda d: d / "x" / f"{LONG}.png", ["--plot", "bytes long, more than the"]),
    (lambda d: d / "loop" / "f.png", ["--plot", "Too many levels of symbolic links"]),
    (lambda d: d / "self.png", ["--plot", "cannot write the file", "symbolic links"]),
    (lambda d: d / "file.txt" / "f.png", ["--plot", "is a file, not a directory"]),
    (lambda d: d / "missing" / "f.png", ["--plot", "does not exist"]),
    (lambda d: d, ["--plot", "suffix"]),
])
def test_check_output_path_refuses_paths_that_cannot_be_written(tmp_path, make, fragments):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    (tmp_path / "self.png").symlink_to(tmp_path / "self.png")
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ParameterError) as info:
        check_output_path("--plot", make(tmp_path), formats=("png",))
    for fragment in fragments:
        assert fragment in str(info.value)


def test_check_output_path_refuses_a_directory_named_like_a_file(tmp_path):
    (tmp_path / "fig.png").mkdir()
    with pytest.raises(ParameterError, match="it is a directory, give a file name"):
        check_output_path("--plot", tmp_path / "fig.png", formats=("png",))


@pytest.mark.parametrize("make, fragments", [
    (lambda d: d / LONG, ["--out", "bytes long"]),
    (lambda d: d / "new" / LONG / "x", ["--out", "bytes long"]),     # refused before 'new' is made
    (lambda d: d / "loop", ["--out", "symbolic links"]),
    (lambda d: d / "loop" / "x", ["--out", "symbolic links"]),
    (lambda d: d / "file.txt", ["--out", "it is a file, not a directory"]),
    (lambda d: d / "file.txt" / "a" / "b", ["--out", "file.txt' is a file, not a directory"]),
])
def test_check_output_dir_refuses_what_cannot_be_a_directory(tmp_path, make, fragments):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ParameterError) as info:
        check_output_dir("--out", make(tmp_path))
    for fragment in fragments:
        assert fragment in str(info.value)
    assert not (tmp_path / "new").exists()


def test_same_file_through_any_spelling_or_link(tmp_path):
    road = tmp_path / "road.csv"
    road.write_text("0,0\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "soft.csv").symlink_to(road)
    os.link(road, tmp_path / "hard.csv")
    (tmp_path / "dangling.csv").symlink_to(tmp_path / "later.csv")
    assert same_file(road, tmp_path / "sub" / ".." / "road.csv")
    assert same_file(road, tmp_path / "soft.csv")
    assert same_file(road, tmp_path / "hard.csv")                     # same inode
    assert same_file(tmp_path / "dangling.csv", tmp_path / "later.csv")  # neither exists yet
    assert not same_file(road, tmp_path / "other.csv")
    (tmp_path / "copy.csv").write_text("0,0\n")
    assert not same_file(road, tmp_path / "copy.csv")


def test_check_distinct_names_both_options(tmp_path):
    road = tmp_path / "road.csv"
    road.write_text("0,0\n")
    os.link(road, tmp_path / "hard.csv")
    with pytest.raises(ParameterError, match=r"--csv = '.*hard.csv' is not allowed: it is the --file input"):
        check_distinct(inputs={"--file": str(road)}, outputs={"--csv": str(tmp_path / "hard.csv")})
    with pytest.raises(ParameterError, match=r"--csv = .* is not allowed: it is the --plot file"):
        check_distinct(inputs={}, outputs={"--plot": str(tmp_path / "x.png"),
                                           "--csv": str(tmp_path / "." / "x.png")})
    check_distinct(inputs={"--file": str(road)}, outputs={"--csv": str(tmp_path / "out.csv")})


def test_an_input_inside_an_output_directory_is_refused(tmp_path):
    out = tmp_path / "results"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "car.toml").write_text("m_s = 1\n")
    os.link(out / "figures" / "car.toml", tmp_path / "car.toml")      # the same file, outside
    for spelled in (out / "figures" / "car.toml", tmp_path / "car.toml"):
        with pytest.raises(ParameterError, match=r"--out = .* it holds the --params input"):
            check_distinct(inputs={"--params": str(spelled)}, outputs={}, directories={"--out": str(out)})
    (tmp_path / "elsewhere.toml").write_text("m_s = 1\n")
    check_distinct(inputs={"--params": str(tmp_path / "elsewhere.toml")}, outputs={},
                   directories={"--out": str(out)})
