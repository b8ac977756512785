"""The frame and latency bookkeeping of one load-test session, apart from sockets and Locust so
that it can be tested against a fake clock (test_accounting.py).

A viewer sends Camera messages with increasing seq; the server coalesces them, so a Frame
answers the newest camera it saw (Frame.camera_seq) and the cameras before it never get one.
Motion-to-photon latency is the time from sending camera `seq` to receiving the first Frame with
camera_seq == seq. A later Frame with the same seq is a refinement (the camera rested; INTERACTIVE
drafts are refined to lossless): it counts as a frame, and its latency is measured from the same
camera, so it includes the server's refine delay. An inspector's change (crop, edges, shading)
is answered by the first Frame or EdgeOverlay after it."""
from dataclasses import dataclass, field


@dataclass
class Measurement:
    """One server message as the load test reports it: kind "frame", "refine" or "reply";
    latency_ms None when nothing sent by this client is answered by it."""
    kind: str
    latency_ms: float | None
    nbytes: int


@dataclass
class FrameAccounting:
    clock: object  # a callable returning seconds (time.monotonic, or a test's fake clock)
    # Sent cameras not yet shown, by seq; bounded by the newest shown (older ones are coalesced).
    pending: dict = field(default_factory=dict)
    shown_seq: int | None = None
    shown_sent_at: float = 0.0
    change_sent_at: float | None = None  # the inspector's change waiting for its reply
    frames: int = 0
    replies: int = 0
    coalesced: int = 0
    bytes: int = 0
    first_frame_at: float | None = None
    last_frame_at: float | None = None
    started_at: float | None = None

    def start(self):
        """The session is ready (Welcome received): its time for fps counts from now."""
        self.started_at = self.clock()

    def camera_sent(self, seq):
        self.pending[seq] = self.clock()

    def change_sent(self):
        self.change_sent_at = self.clock()

    def frame(self, camera_seq, nbytes):
        now = self.clock()
        self.frames += 1
        self.bytes += nbytes
        if self.first_frame_at is None:
            self.first_frame_at = now
        self.last_frame_at = now
        if self.change_sent_at is not None:
            return self._reply(now, nbytes)
        sent = self.pending.pop(camera_seq, None)
        if sent is not None:
            older = [s for s in self.pending if s < camera_seq]
            for s in older:
                del self.pending[s]
            self.coalesced += len(older)
            self.shown_seq, self.shown_sent_at = camera_seq, sent
            return Measurement("frame", (now - sent) * 1000.0, nbytes)
        if camera_seq == self.shown_seq:
            return Measurement("refine", (now - self.shown_sent_at) * 1000.0, nbytes)
        return Measurement("frame", None, nbytes)

    def overlay(self, nbytes):
        """An EdgeOverlay: the reply to a threshold change, else part of the frame before it."""
        self.bytes += nbytes
        if self.change_sent_at is None:
            return None
        return self._reply(self.clock(), nbytes)

    def _reply(self, now, nbytes):
        latency = (now - self.change_sent_at) * 1000.0
        self.change_sent_at = None
        self.replies += 1
        return Measurement("reply", latency, nbytes)

    def waiting_since(self):
        """When the oldest camera or change still unanswered was sent; None when nothing waits."""
        times = list(self.pending.values())
        if self.change_sent_at is not None:
            times.append(self.change_sent_at)
        return min(times) if times else None

    def fps(self):
        """Frames per second since start() (0 before it, or for no frames)."""
        if self.started_at is None or not self.frames:
            return 0.0
        elapsed = self.clock() - self.started_at
        return self.frames / elapsed if elapsed > 0 else 0.0

    def record(self, user_type):
        """What the report keeps of this session (users-*.json)."""
        elapsed = self.clock() - self.started_at if self.started_at is not None else 0.0
        return {"type": user_type, "frames": self.frames, "replies": self.replies, "bytes": self.bytes,
                "coalesced": self.coalesced, "seconds": round(elapsed, 3), "fps": round(self.fps(), 3)}
