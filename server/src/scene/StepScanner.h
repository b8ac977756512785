// StepScanner: finds where the steps of a multi-step file begin without parsing a particle, the
// one streaming pass behind a series' index (scene/SeriesIndex.h). For a LAMMPS dump it reads the
// block headers (ITEM: TIMESTEP, NUMBER OF ATOMS, ATOMS) and skips the declared number of atom
// lines; for XYZ the count line and the comment line, then skips the count. It can start at any
// step boundary (the end of an earlier scan), which is how a followed file's appended steps are
// found. scan_file_header() is the one-file-one-step counterpart for the other formats: the
// particle count and columns from the header where the format has them.
//
// A step that the file ends inside (a dump still being written, a truncated copy) is not listed:
// the scan stops before it and says so in `problems`, naming the line; so does anything that is
// not a step header where one must begin. Steps before it are kept.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scene/LoadOptions.h"

namespace vicinity {

struct ScannedStep {
  std::uint64_t offset = 0;             // first byte of the step (its ITEM: TIMESTEP / count line)
  std::uint64_t line = 0;               // that line's number, 1-based
  std::optional<std::uint64_t> count;   // particles the step declares; nullopt: unknown until loaded
  std::optional<std::int64_t> timestep; // LAMMPS ITEM: TIMESTEP; extended XYZ timestep= / step=
  std::optional<double> time;           // extended XYZ Time= (simulation time, not a step number)
  std::string columns;                  // what the step's records hold, compared across steps
};

struct StepScan {
  std::vector<ScannedStep> steps;
  std::uint64_t end_offset = 0;  // after the last complete step: where the next scan starts
  std::uint64_t end_line = 0;    // the number of the line before end_offset
  std::vector<std::string> problems;  // each "FILE:LINE: what", at most one per scan (it stops there)
};

// Steps of a LAMMPS dump (Format::Lammps) or XYZ file (Format::Xyz), from `offset` (a step
// boundary; `line_before` numbers the lines) to the end of the file. Throws InputError only when
// the file cannot be read.
StepScan scan_steps(const std::string& path, Format format, std::uint64_t offset = 0, std::uint64_t line_before = 0);

// One file as one step (a numbered series): count and columns from PLY and CSV headers, the
// first step of a dump or XYZ file, nothing for the other formats. Throws InputError when the
// file holds no complete step.
ScannedStep scan_file_header(const std::string& path, Format format);

}  // namespace vicinity
