"""docker/ without building the image (`make test-image`, tests/image/, builds and runs it): this
keeps its package lists honest against deps/apt-packages.txt (the one list `make deps` installs)
and the binary `make build` produced, and runs its entrypoint and healthcheck against that binary.

- The build stage installs packages only through deps/install.sh (after COPY deps/), in the
  `build` profile (the list without its [test] lines), and that profile can build: it holds every
  -dev package the binary's libraries come from.
- The runtime stage installs exactly the file docker/runtime-packages.sh writes in the build
  stage from ldd of the binary; that script, run here on VICINITY_BIN, names a package for every
  library ldd lists (checked again here, independently), and each is a dependency (transitively)
  of a package in the list: no runtime package the list does not account for.
- Any package a Dockerfile installs by name is in the list.
- The bases are build arguments whose defaults are the registry's debian:12 and debian:12-slim
  (make image gives its debootstrap bases instead).
- docker/entrypoint.sh serves with a token and a demo scene, docker/healthcheck.sh gets 200 with the
  token and fails without, and SIGTERM to the entrypoint's process (exec'd: the server) exits 0.
"""

import functools
import os
import re
import signal
import subprocess
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCKERFILE = ROOT / "docker" / "Dockerfile"
LIST = ROOT / "deps" / "apt-packages.txt"
BIN = os.environ.get("VICINITY_BIN", str(ROOT / "build" / "release" / "bin" / "vicinity"))


def listed(profile="all"):
    out = subprocess.run([str(ROOT / "deps" / "install.sh"), "--print"], env={**os.environ, "VICINITY_DEPS_PROFILE": profile},
                         check=True, capture_output=True, text=True).stdout
    return out.split()


def stages(path=DOCKERFILE):
    """{stage name: [instructions]}; each instruction's continuation lines joined, comments dropped."""
    text = re.sub(r"\\\n", " ", "\n".join(l for l in path.read_text().splitlines() if not l.lstrip().startswith("#")))
    result, current = {}, None
    for line in text.splitlines():
        line = line.strip()
        if not line:
            continue
        m = re.match(r"FROM\s+\S+\s+AS\s+(\S+)$", line, re.I)
        if m:
            current = m.group(1)
            result[current] = []
        elif current is None:
            if not re.match(r"ARG\s", line):  # the base images' build arguments (make image gives them)
                pytest.fail(f"{path}: instruction other than ARG before the first named FROM: {line}")
        else:
            result[current].append(line)
    return result


def installed_by_name(instruction):
    """Packages an `apt-get install` in a RUN names literally (options and other commands skipped)."""
    names = []
    for command in re.split(r"&&|;|\|\|", instruction):
        words = command.split()
        if "apt-get" in words and "install" in words and words.index("install") > words.index("apt-get"):
            names += [w for w in words[words.index("install") + 1:] if not w.startswith("-")]
    return names


def dependency_closure(roots):
    """Installed packages reachable from roots through Depends and Pre-Depends (alternatives: any
    installed one; virtual packages: whoever provides them)."""
    out = subprocess.run(["dpkg-query", "-W", "-f=${Package}\t${db:Status-Status}\t${Depends}, ${Pre-Depends}\t${Provides}\n"],
                         check=True, capture_output=True, text=True).stdout
    depends, providers = {}, {}
    for line in out.splitlines():
        name, status, deps, provides = line.split("\t")
        if status != "installed":
            continue
        depends[name] = [[re.sub(r"[ (].*|:.*", "", alt.strip()) for alt in dep.split("|")] for dep in deps.split(",") if dep.strip()]
        for p in provides.split(","):
            if p.strip():
                providers.setdefault(re.sub(r"[ (].*|:.*", "", p.strip()), []).append(name)
    seen, todo = set(), [r for r in roots if r in depends]
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        for alternatives in depends[p]:
            for alt in alternatives:
                for q in [alt] * (alt in depends) + providers.get(alt, []):
                    todo.append(q)
    return seen


@functools.cache
def runtime_packages():
    result = subprocess.run([str(ROOT / "docker" / "runtime-packages.sh"), BIN], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout.split()


def test_build_stage_installs_the_list_through_install_sh():
    build = stages()["build"]
    copy = [i for i, line in enumerate(build) if re.match(r"COPY\s+deps/?\s", line)]
    install = [i for i, line in enumerate(build) if line.startswith("RUN") and "deps/install.sh" in line]
    assert copy and install and copy[0] < install[0], "the build stage must COPY deps/ and then RUN deps/install.sh"
    assert any(re.search(r"VICINITY_DEPS_PROFILE=build\b", line) for line in build if line.startswith("ENV")), \
        "the build stage installs the build profile (ENV VICINITY_DEPS_PROFILE=build, which `make build` keeps)"
    # `make build-server`: `make build`'s release binary and web/dist, without the unit tests.
    assert any(line.startswith("RUN") and re.search(r"\bmake build-server\b", line) for line in build)
    named = [p for line in build for p in installed_by_name(line)]
    assert not named, f"the build stage installs {named} by name: add them to deps/apt-packages.txt instead"


def test_build_profile_leaves_out_only_test_packages_and_can_build():
    everything, build = listed("all"), listed("build")
    assert set(build) < set(everything)
    assert "chromium" not in build and "python3-pytest" not in build
    # What `make build-server` runs: the toolchain, CMake/Ninja, protoc, node/npm, GoogleTest (CMake's
    # configure step finds it even when the unit tests are not compiled).
    for needed in ("g++", "cmake", "ninja-build", "make", "protobuf-compiler", "nodejs", "npm", "libgtest-dev"):
        assert needed in build, needed
    # Every runtime library of the binary comes with a package of the build profile.
    closure = dependency_closure(build)
    missing = [p for p in runtime_packages() if p not in closure]
    assert not missing, f"the binary links libraries of {missing}, which the build profile does not install"


def test_runtime_stage_installs_exactly_the_derived_packages():
    s = stages()
    build, runtime = s["build"], s["runtime"]
    assert any(line.startswith("RUN") and "docker/runtime-packages.sh build/release/bin/vicinity > /runtime-packages.txt" in line
               for line in build), "the build stage derives the runtime packages from the built binary"
    assert any(re.match(r"COPY\s+--from=build\s+/runtime-packages.txt\s+(\S+)", line) for line in runtime)
    dest = next(re.match(r"COPY\s+--from=build\s+/runtime-packages.txt\s+(\S+)", line).group(1)
                for line in runtime if re.match(r"COPY\s+--from=build\s+/runtime-packages.txt", line))
    installs = [line for line in runtime if line.startswith("RUN") and "apt-get" in line and "install" in line]
    assert len(installs) == 1 and f"xargs -a {dest} apt-get install" in installs[0], installs
    assert installed_by_name(installs[0]) == [], "the runtime stage installs nothing by name"
    copied = " ".join(line for line in runtime if line.startswith("COPY"))
    assert "/src/build/release/bin/vicinity" in copied and "/src/web/dist" in copied
    assert any(re.match(r"USER\s+(10001|vicinity)\b", line) for line in runtime), "runtime runs as the non-root user"
    for directive in ('VOLUME ["/data", "/state"]', "EXPOSE 8080", 'ENTRYPOINT ["/usr/local/bin/vicinity-entrypoint"]'):
        assert directive in runtime, directive
    assert any(line.startswith("HEALTHCHECK") and "vicinity-healthcheck" in line for line in runtime)


def test_runtime_packages_cover_every_linked_library_and_come_from_the_list():
    packages = runtime_packages()
    assert "libembree3-3" in packages and "libwebsockets17" in packages, packages
    # Independently of the script: each library ldd resolves is owned by one of its packages.
    ldd = subprocess.run(["ldd", BIN], check=True, capture_output=True, text=True).stdout
    libs = re.findall(r"=> (/\S+)", ldd) + re.findall(r"^\s*(/\S+)", ldd, re.M)
    assert libs
    spellings = {lib: {lib, "/usr" + lib, lib.removeprefix("/usr"), os.path.realpath(lib), "/usr" + os.path.realpath(lib),
                       os.path.realpath(lib).removeprefix("/usr")} for lib in libs}
    r = subprocess.run(["dpkg", "-S", *sorted(set().union(*spellings.values()))], capture_output=True, text=True)
    owners_of = {}
    for line in r.stdout.splitlines():
        if ": " in line and not line.startswith("diversion"):
            names, path = line.split(": ", 1)
            owners_of.setdefault(path, set()).update(n.strip().split(":")[0] for n in names.split(","))
    for lib in libs:
        owners = set().union(*(owners_of.get(p, set()) for p in spellings[lib]))
        assert owners & set(packages), f"{lib} (owned by {owners or 'no package'}) is not provided by {packages}"
    # ... and each is a (transitive) dependency of the list: a -dev package's runtime library,
    # the compiler's libstdc++ / libgcc / libc, or a library those need (libssl3 for libwebsockets).
    closure = dependency_closure(listed("all"))
    stray = [p for p in packages if p not in closure]
    assert not stray, f"runtime packages {stray} are not accounted for by deps/apt-packages.txt"


def test_bases_default_to_the_registry_images():
    text = DOCKERFILE.read_text()
    assert re.search(r"^ARG BASE_IMAGE=debian:12$", text, re.M) and re.search(r"^ARG RUNTIME_BASE_IMAGE=debian:12-slim$", text, re.M)
    assert re.search(r"^FROM \$\{BASE_IMAGE\} AS build$", text, re.M)
    assert re.search(r"^FROM \$\{RUNTIME_BASE_IMAGE\} AS runtime$", text, re.M)
    assert text.index("ARG BASE_IMAGE") < text.index("FROM "), "an ARG used in FROM comes before the first FROM"


def test_packages_installed_by_name_are_in_the_list():
    everything = set(listed("all"))
    for name, instructions in stages().items():
        if name == "mpi":
            continue  # test_mpi_target
        for line in instructions:
            stray = [p for p in installed_by_name(line) if p not in everything]
            assert not stray, f"stage {name} installs {stray}, which deps/apt-packages.txt does not list"


def test_mpi_target():
    s = stages()
    assert "mpi" in s, "docker/Dockerfile has an mpi target"
    users = [line for line in s["mpi"] if line.startswith("USER")]
    assert users and re.match(r"USER\s+(10001|vicinity)\b", users[-1]), "the mpi target ends as the non-root user"
    named = [p for line in s["mpi"] for p in installed_by_name(line)]
    assert named == ["openmpi-bin"], named
    if "openmpi-bin" not in listed("all"):
        pytest.skip("deps/apt-packages.txt has no openmpi-bin yet (the MPI bake work adds it and libopenmpi-dev)")
    assert "libopenmpi-dev" in listed("build")


def test_entrypoint_and_healthcheck_against_the_real_server():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "data").mkdir()
        (tmp / "state").mkdir()
        env = {**os.environ, "PATH": f"{Path(BIN).parent}:{os.environ['PATH']}", "VICINITY_TOKEN": "t0ken",
               "VICINITY_DATA": str(tmp / "data"), "VICINITY_STATE": str(tmp / "state"),
               "VICINITY_WEB": str(ROOT / "web" / "dist" if (ROOT / "web" / "dist").is_dir() else ROOT / "web"), "TMPDIR": str(tmp), "VICINITY_DEMO_PARTICLES": "2000"}
        without = subprocess.run([str(ROOT / "docker" / "entrypoint.sh")], env={**env, "VICINITY_TOKEN": ""},
                                 capture_output=True, text=True, timeout=30)
        assert without.returncode == 2 and "VICINITY_TOKEN" in without.stderr
        proc = subprocess.Popen([str(ROOT / "docker" / "entrypoint.sh"), "serve", "--listen", "127.0.0.1:0"], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            line = proc.stdout.readline()
            m = re.search(r"listening on http://127\.0\.0\.1:(\d+)/", line)
            assert m, (line, proc.stderr.read() if proc.poll() is not None else "")
            assert (tmp / "vicinity-demo" / "fireball.ply").is_file()
            with open(f"/proc/{proc.pid}/cmdline") as f:
                argv = f.read().split("\0")
            assert Path(argv[0]).name == "vicinity" and argv[1] == "serve", f"the entrypoint execs the server: {argv}"
            assert ["--token", "t0ken"] == argv[argv.index("--token"):argv.index("--token") + 2]
            check = [str(ROOT / "docker" / "healthcheck.sh")]
            ok = subprocess.run(check, env={**env, "VICINITY_PORT": m.group(1)}, capture_output=True, text=True, timeout=10)
            assert ok.returncode == 0, ok.stderr
            bad = subprocess.run(check, env={**env, "VICINITY_PORT": m.group(1), "VICINITY_TOKEN": "wrong"},
                                 capture_output=True, text=True, timeout=10)
            assert bad.returncode == 1 and "401" in bad.stderr
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=20) == 0
        finally:
            if proc.poll() is None:  # its own process group: a server left by a broken entrypoint goes too
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def test_compose_file_serves_the_runtime_target_with_both_volumes():
    # Plain text checks: PyYAML is not in deps/apt-packages.txt, and `docker compose config` needs Docker.
    text = (ROOT / "docker" / "compose.yaml").read_text()
    for needed in ("context: ..", "dockerfile: docker/Dockerfile", "target: runtime", "env_file: vicinity.env",
                   ":8080\"", ":/data:ro\"", "- state:/state", "restart: unless-stopped", "init: true"):
        assert needed in text, needed
    code = "\n".join(line.split("#")[0] for line in text.splitlines())
    assert "VICINITY_TOKEN" not in code, "the token comes from the env file, never the compose file"
    assert "VICINITY_TOKEN=" in (ROOT / "docker" / "vicinity.env.example").read_text()
    assert "/docker/vicinity.env" in (ROOT / ".gitignore").read_text().splitlines()


def test_a_failed_base_download_says_so_on_one_line_and_fails(tmp_path):
    """`make image` without the Debian archive (no network): debootstrap-base.sh names what it
    could not fetch on one line and exits non-zero, so `make test-image` never passes silently."""
    if os.geteuid() != 0:
        pytest.skip("debootstrap-base.sh needs root, as make image does")
    # Port 9 (discard) on loopback: nothing listens, the fetch is refused at once.
    r = subprocess.run([str(ROOT / "docker" / "debootstrap-base.sh"), str(tmp_path / "image"), "bookworm", "http://127.0.0.1:9/debian"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1
    assert r.stdout == ""
    assert r.stderr.splitlines() == [
        "make image: debootstrap's download failed: cannot fetch http://127.0.0.1:9/debian/dists/bookworm/Release (no network?)"]
