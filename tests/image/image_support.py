"""Running the images of `make image` without a daemon: a buildah working container per image,
commands in it through `buildah run --isolation chroot` (the image's user and environment, the
host's network and process table: the server's 127.0.0.1 is the host's), and the image's server
started through its entrypoint. buildah finds the storage and docker/containers.conf through
CONTAINERS_STORAGE_CONF and CONTAINERS_CONF (make test-image sets both)."""
import os
import pathlib
import signal
import subprocess
import tempfile
import threading

import rest_support as rs


def buildah(*args, timeout=120):
    """stdout of `buildah ARGS`; fails with its stderr."""
    r = subprocess.run(["buildah", *map(str, args)], capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError(f"buildah {' '.join(map(str, args))}: {r.stderr.strip()}")
    return r.stdout


class Container:
    """A working container of IMAGE (`buildah from`), removed by remove()."""

    def __init__(self, image):
        self.image = image
        self.name = buildah("from", "--quiet", "--pull=never", image).strip()
        self._root = None

    def command(self, *argv, env=None):
        options = ["--isolation", "chroot"]
        for key, value in (env or {}).items():
            options += ["--env", f"{key}={value}"]
        return ["buildah", "run", *options, self.name, "--", *map(str, argv)]

    def run(self, *argv, env=None, timeout=120):
        return subprocess.run(self.command(*argv, env=env), capture_output=True, text=True, timeout=timeout)

    def copy_in(self, source, dest):
        """A host file into the container, owned by the image's user (as a mounted volume would be)."""
        buildah("copy", "--quiet", "--chown", "10001:10001", self.name, source, dest)

    def host_path(self, inside):
        """Where a path of the container lies on the host (buildah mount), to read its files' bytes."""
        if self._root is None:
            self._root = pathlib.Path(buildah("mount", self.name).strip())
        return self._root / inside.lstrip("/")

    def remove(self):
        buildah("rm", self.name)  # unmounts too


class ImageServer(rs.RestClient):
    """`vicinity-entrypoint serve --listen 127.0.0.1:0 ARGS` in a container with VICINITY_TOKEN and
    VICINITY_SCENE (the scene's path in the container) set; the port comes from the server's one
    stdout line.
    REST requests send the token."""

    def __init__(self, container, token, scene, *args, timeout=60):
        self.log_file = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(container.command("/usr/local/bin/vicinity-entrypoint", "serve", "--listen", "127.0.0.1:0",
                                                       *args, env={"VICINITY_TOKEN": token, "VICINITY_SCENE": scene}),
                                     stdout=subprocess.PIPE, stderr=self.log_file, text=True, start_new_session=True)
        first = []
        threading.Thread(target=lambda: first.append(self.proc.stdout.readline().strip()), daemon=True).start()
        rs.wait_for(lambda: first or self.proc.poll() is not None, timeout, "the server's listening line")
        if not (first and self.take_address(first[0])):
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
            raise RuntimeError(f"the image's server did not start: stdout {first!r}, stderr {self.log()!r}")
        threading.Thread(target=self.proc.stdout.read, daemon=True).start()  # a chatty server never blocks
        self.headers = {"Authorization": f"Bearer {token}"}
        self.token = token

    def log(self):
        self.log_file.seek(0)
        return self.log_file.read().decode(errors="replace")[-4000:]

    def server_pid(self):
        """The vicinity process under `buildah run` (chroot isolation shares the host's process table)."""
        todo = [self.proc.pid]
        while todo:
            pid = todo.pop()
            if pathlib.Path(f"/proc/{pid}/comm").read_text().strip() == "vicinity":
                return pid
            for task in pathlib.Path(f"/proc/{pid}/task").iterdir():
                todo += [int(c) for c in (task / "children").read_text().split()]
        raise AssertionError("no vicinity process under buildah run")

    def stop(self, timeout=30):
        """SIGTERM to the server, as `docker stop` sends it (buildah's own handler would kill it),
        then buildah's exit code: the server's."""
        if self.proc.poll() is None:
            os.kill(self.server_pid(), signal.SIGTERM)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)  # its own session: buildah and the server
            self.proc.wait()
            raise AssertionError(f"the image's server did not exit within {timeout} s of SIGTERM\n{self.log()}")
