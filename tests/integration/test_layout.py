"""The server's layout keeps its promises (docs/ARCHITECTURE.md): libwebsockets is the transport's
alone, so only server/src/net/ includes its header or links it, and the stages below net/ never
reach up into it (session/ is the viewer session without the transport; app/ wires them).

The checks read the sources, not a build: a stray `#include <libwebsockets.h>` in session/ or a
`#include "net/Server.h"` in render/ fails here before anyone builds.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "server" / "src"
SOURCE_SUFFIXES = {".h", ".hpp", ".cpp", ".cc"}

LWS_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](libwebsockets\.h|libwebsockets/[^>"]+|lws_[^>"]+)[>"]', re.M)
NET_INCLUDE = re.compile(r'^\s*#\s*include\s*"net/[^"]+"', re.M)
LWS_LINK = re.compile(r"PkgConfig::LWS|pkg_check_modules\(\s*LWS\b")

# Folders allowed to include net/'s headers: net/ itself and the command line that starts the server.
NET_USERS = {"net", "app"}


def sources(src: Path):
    for path in sorted(src.rglob("*")):
        if path.suffix in SOURCE_SUFFIXES and path.is_file():
            yield path


def module_of(path: Path, src: Path) -> str:
    return path.relative_to(src).parts[0]


def lws_outside_net(src: Path) -> list[str]:
    """Files outside net/ that include a libwebsockets header, or CMake files that link it."""
    found = [str(p.relative_to(src)) for p in sources(src) if module_of(p, src) != "net" and LWS_INCLUDE.search(p.read_text())]
    found += [
        str(p.relative_to(src))
        for p in sorted(src.rglob("CMakeLists.txt"))
        if module_of(p, src) != "net" and LWS_LINK.search(p.read_text())
    ]
    return found


def net_includes_below_net(src: Path) -> list[str]:
    """Files of the stages below net/ (everything but net/ and app/) that include a net/ header."""
    return [str(p.relative_to(src)) for p in sources(src) if module_of(p, src) not in NET_USERS and NET_INCLUDE.search(p.read_text())]


def test_only_net_includes_or_links_libwebsockets():
    assert lws_outside_net(SRC) == []
    # And net/ really is where it is used (the check is not vacuous).
    assert LWS_INCLUDE.search((SRC / "net" / "Server.h").read_text())
    assert LWS_LINK.search((SRC / "net" / "CMakeLists.txt").read_text())


def test_no_stage_below_net_includes_net():
    assert net_includes_below_net(SRC) == []


def test_the_checks_find_what_they_look_for(tmp_path):
    (tmp_path / "net").mkdir()
    (tmp_path / "net" / "Server.h").write_text("#include <libwebsockets.h>\n")
    (tmp_path / "session").mkdir()
    (tmp_path / "session" / "Session.h").write_text('#include "render/Renderer.h"\n')
    assert lws_outside_net(tmp_path) == []
    assert net_includes_below_net(tmp_path) == []

    (tmp_path / "session" / "Bad.h").write_text("// a comment\n  #  include <libwebsockets.h>\n")
    (tmp_path / "session" / "Worse.cpp").write_text('#include "net/Server.h"\n')
    (tmp_path / "session" / "CMakeLists.txt").write_text("target_link_libraries(x PUBLIC PkgConfig::LWS)\n")
    assert lws_outside_net(tmp_path) == ["session/Bad.h", "session/CMakeLists.txt"]
    assert net_includes_below_net(tmp_path) == ["session/Worse.cpp"]
