"""One load-test WebSocket session: a real client (websocket-client, which gevent's monkey patching,
done by `import locust`, makes cooperative) speaking the protocol of proto/vicinity.proto through
the Python module protoc generates from it, reporting every Frame, refinement and reply to
Locust as a request: request_type "WS", name "<user type> <kind>", response_time the latency
(accounting.py says which), response_length the message's bytes. Error messages are failures
unless the session is expecting one (the malformed user)."""
import socket
import time

import gevent
import gevent.event
import websocket

from accounting import FrameAccounting
from protocol import parse, pb


class SessionError(Exception):
    """Something the server did that a well-behaved client should never see."""


class WsSession:
    def __init__(self, url, user_type, environment, clock=time.monotonic, read_interval_s=0.0, rcvbuf=None):
        self.url, self.user_type, self.environment = url, user_type, environment
        self.clock = clock
        self.acc = FrameAccounting(clock)
        self.read_interval_s = read_interval_s  # > 0: a slow reader (one message per interval)
        self.rcvbuf = rcvbuf
        self.ws = None
        self.welcome = None
        self.change_name = None
        self.replied = gevent.event.Event()
        self.expected_error = None  # the name to report an expected Error under (malformed user)
        self.errors = []            # (code, field) of every Error received
        self.closing = False
        self.receiver = None

    # ---- reporting ----
    def report(self, name, latency_ms, nbytes, exception=None):
        self.environment.events.request.fire(request_type="WS", name=f"{self.user_type} {name}",
                                             response_time=latency_ms, response_length=nbytes,
                                             exception=exception, context={})

    # ---- connection ----
    def connect(self, hello_bytes, timeout=20):
        started = self.clock()
        sockopt = ((socket.SOL_SOCKET, socket.SO_RCVBUF, self.rcvbuf),) if self.rcvbuf else ()
        try:
            self.ws = websocket.create_connection(self.url, timeout=timeout, sockopt=sockopt,
                                                  enable_multithread=True)
            self.ws.send_binary(hello_bytes)
            while self.welcome is None:
                m = parse(self.ws.recv())
                if m.WhichOneof("kind") == "welcome":
                    self.welcome = m.welcome
                elif m.WhichOneof("kind") == "error":
                    raise SessionError(f"Hello refused: {m.error.message}")
        except Exception as e:  # noqa: BLE001 - any failure to connect is reported, and the user stops
            self.report("connect", (self.clock() - started) * 1000.0, 0, e)
            raise
        self.ws.settimeout(None)
        self.report("connect", (self.clock() - started) * 1000.0, 0)
        self.acc.start()
        self.receiver = gevent.spawn(self._receive_loop)

    def send(self, data):
        self.ws.send_binary(data)

    def close(self):
        self.closing = True
        if self.receiver is not None:
            self.receiver.kill(block=False)
        if self.ws is not None:
            try:
                self.ws.close(timeout=1)
            except Exception:  # noqa: BLE001 - the server may have gone already
                pass

    # ---- what arrives ----
    def _receive_loop(self):
        try:
            while not self.closing:
                data = self.ws.recv()
                if not data:
                    if not self.closing:
                        self.report("connection", 0, 0, SessionError("the server closed the connection"))
                    return
                self.on_message(data)
                if self.read_interval_s > 0:
                    gevent.sleep(self.read_interval_s)
        except Exception as e:  # noqa: BLE001 - a dropped connection is a failure, once
            if not self.closing:
                self.report("connection", 0, 0, e)

    def on_message(self, data):
        m = parse(data)
        kind = m.WhichOneof("kind")
        if kind == "frame":
            r = self.acc.frame(m.frame.camera_seq, len(data))
            self._report_measurement(r)
        elif kind == "edge_overlay":
            r = self.acc.overlay(len(data))
            if r is not None:
                self._report_measurement(r)
        elif kind == "error":
            self.errors.append((m.error.code, m.error.field))
            if self.expected_error is not None:
                name, sent_at = self.expected_error
                self.expected_error = None
                self.report(name, (self.clock() - sent_at) * 1000.0, len(data))
                self.replied.set()
            else:
                self.report("error", 0, len(data),
                            SessionError(f"Error {pb().ErrorCode.Name(m.error.code)} {m.error.field}: {m.error.message}"))

    def _report_measurement(self, r):
        if r.kind == "reply":
            self.report(self.change_name or "reply", r.latency_ms, r.nbytes)
            self.replied.set()
        elif r.latency_ms is not None:
            self.report(r.kind, r.latency_ms, r.nbytes)

    # ---- an inspector's change, or a malformed message, and its answer ----
    def change(self, name, data, timeout_s):
        """Sends a change (reported as "<user type> <name>") and waits for its Frame or
        EdgeOverlay; a failure when none comes in time."""
        self.change_name = name
        self.replied.clear()
        self.acc.change_sent()
        sent_at = self.clock()
        self.send(data)
        if not self.replied.wait(timeout_s):
            self.acc.change_sent_at = None
            self.report(name, (self.clock() - sent_at) * 1000.0, 0, SessionError(f"no reply in {timeout_s} s"))

    def expect_error(self, name, data, timeout_s):
        """Sends a bad message (reported as "<user type> <name>") and waits for its Error reply;
        a failure when none comes in time."""
        self.replied.clear()
        sent_at = self.clock()
        self.expected_error = (name, sent_at)
        self.send(data)
        if not self.replied.wait(timeout_s):
            self.expected_error = None
            self.report(name, (self.clock() - sent_at) * 1000.0, 0, SessionError(f"no Error reply in {timeout_s} s"))
