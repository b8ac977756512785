"""The load test's frame and latency accounting (accounting.py) against a fake clock."""
import pytest

from accounting import FrameAccounting


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now

    def advance(self, ms):
        self.now += ms / 1000.0


@pytest.fixture
def clock():
    return FakeClock()


def test_latency_is_camera_sent_to_the_first_frame_showing_it(clock):
    acc = FrameAccounting(clock)
    acc.start()
    acc.camera_sent(1)
    clock.advance(40)
    m = acc.frame(1, 1000)
    assert (m.kind, m.latency_ms, m.nbytes) == ("frame", pytest.approx(40.0), 1000)
    assert acc.waiting_since() is None


def test_coalesced_cameras_are_dropped_and_the_frame_times_its_own_camera(clock):
    acc = FrameAccounting(clock)
    acc.start()
    for seq in (1, 2, 3):
        acc.camera_sent(seq)
        clock.advance(20)
    acc.camera_sent(4)  # sent at +60 ms
    clock.advance(10)
    m = acc.frame(3, 500)  # the server rendered camera 3: 1 and 2 were coalesced into it
    assert m.kind == "frame" and m.latency_ms == pytest.approx(30.0)
    assert acc.coalesced == 2
    assert sorted(acc.pending) == [4]
    assert acc.waiting_since() == pytest.approx(100.06)


def test_a_refinement_is_a_frame_timed_from_its_camera_and_an_unknown_seq_has_no_latency(clock):
    acc = FrameAccounting(clock)
    acc.start()
    acc.camera_sent(7)
    clock.advance(25)
    acc.frame(7, 100)
    clock.advance(175)
    m = acc.frame(7, 300)
    assert m.kind == "refine" and m.latency_ms == pytest.approx(200.0)
    m = acc.frame(99, 10)
    assert m.kind == "frame" and m.latency_ms is None
    assert acc.frames == 3 and acc.bytes == 410


def test_a_change_is_answered_by_the_next_frame_or_overlay(clock):
    acc = FrameAccounting(clock)
    acc.start()
    assert acc.overlay(50) is None  # an overlay with nothing waiting is part of the frame before it
    acc.change_sent()
    clock.advance(120)
    m = acc.overlay(60)
    assert (m.kind, m.latency_ms) == ("reply", pytest.approx(120.0))
    acc.change_sent()
    clock.advance(300)
    m = acc.frame(0, 2000)
    assert (m.kind, m.latency_ms) == ("reply", pytest.approx(300.0))
    assert acc.replies == 2 and acc.frames == 1 and acc.bytes == 2110


def test_fps_and_the_record_count_from_start(clock):
    acc = FrameAccounting(clock)
    assert acc.fps() == 0.0
    acc.start()
    for seq in range(1, 31):
        acc.camera_sent(seq)
        clock.advance(100)
        acc.frame(seq, 10)
    assert acc.fps() == pytest.approx(10.0)
    r = acc.record("viewer")
    assert r == {"type": "viewer", "frames": 30, "replies": 0, "bytes": 300, "coalesced": 0, "seconds": 3.0, "fps": 10.0}
