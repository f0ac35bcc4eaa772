"""tools/ is rooms, each a CMake library: a room's sources may include only its own headers and
those of the rooms its CMakeLists.txt links (directly or through them), so dependencies point one
way; the libraries below tools/ (world, agents, planners, render) include none of tools/.

A room that includes a header of a room it does not link (a cycle, or a layer skipped upward)
builds today only by accident of link order; this test names the file and the line.
Run: python3 tests/tools/layout_test.py SOURCE_DIR
"""
import pathlib
import re
import sys
import tempfile
import unittest

SOURCE = pathlib.Path(sys.argv.pop(1) if len(sys.argv) > 1 else ".").resolve()
INCLUDE = re.compile(r'^\s*#\s*include\s+"tools/([a-z_]+)/')
LINKED_ROOM = re.compile(r"\bquadplan_tools_([a-z_]+)\b")


def rooms(source):
    """Room name -> the rooms its CMakeLists.txt names (quadplan_tools_X), itself excluded."""
    found = {}
    for cmake in sorted((source / "tools").glob("*/CMakeLists.txt")):
        room = cmake.parent.name
        found[room] = set(LINKED_ROOM.findall(cmake.read_text())) - {room}
    return found


def reachable(graph, room):
    seen, todo = set(), [room]
    while todo:
        for dep in graph.get(todo.pop(), ()):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


def upward_includes(source, graph):
    """'file:line: includes tools/X/ but ROOM links only ...' for every include that breaks the
    rule. The cli and perf rooms sit on top and may include any room."""
    problems = []
    tops = {"cli", "perf"}
    for room in sorted(graph):
        allowed = reachable(graph, room) | {room}
        for path in sorted((source / "tools" / room).glob("*.[ch]pp")):
            for number, line in enumerate(path.read_text().splitlines(), 1):
                match = INCLUDE.match(line)
                if match and room not in tops and match.group(1) not in allowed:
                    problems.append(f"{path.relative_to(source)}:{number}: includes tools/"
                                    f"{match.group(1)}/ but {room} links only "
                                    f"{sorted(allowed - {room}) or 'no other room'}")
    for library in ("world", "agents", "planners", "render"):
        for path in sorted((source / library).rglob("*.[ch]pp")):
            for number, line in enumerate(path.read_text().splitlines(), 1):
                if INCLUDE.match(line):
                    problems.append(f"{path.relative_to(source)}:{number}: {library}/ is below "
                                    "tools/ and may include none of it")
    return problems


def cycle(graph):
    for room in graph:
        if room in reachable(graph, room):
            return room
    return None


class Layout(unittest.TestCase):
    def test_rooms_are_found(self):
        # Without this, a moved tools/ (no */CMakeLists.txt) would pass every check below.
        self.assertTrue({"runs", "stress", "bench", "cli"} <= set(rooms(SOURCE)))

    def test_no_room_includes_one_it_does_not_link(self):
        self.assertEqual(upward_includes(SOURCE, rooms(SOURCE)), [])

    def test_the_rooms_link_without_a_cycle(self):
        self.assertIsNone(cycle(rooms(SOURCE)))

    def test_the_check_finds_an_upward_include(self):
        # The check itself can fail: runs including bench (a room above it) is named.
        graph = {"runs": set(), "bench": {"runs"}}
        with tempfile.TemporaryDirectory() as folder:
            fake = pathlib.Path(folder)
            (fake / "tools" / "runs").mkdir(parents=True)
            (fake / "tools" / "bench").mkdir(parents=True)
            (fake / "tools" / "runs" / "a.cpp").write_text('#include "tools/bench/b.hpp"\n')
            (fake / "tools" / "bench" / "b.hpp").write_text('#include "tools/runs/a.hpp"\n')
            self.assertEqual(upward_includes(fake, graph),
                             ["tools/runs/a.cpp:1: includes tools/bench/ but runs links only "
                              "no other room"])
        self.assertEqual(cycle({"runs": {"bench"}, "bench": {"runs"}}), "runs")


if __name__ == "__main__":
    unittest.main(verbosity=2)
