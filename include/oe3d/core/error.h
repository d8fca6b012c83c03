// The one error channel of oe3d: every failure a caller can act on is one of these exceptions.
// `main()` maps them to a one-line message and an exit code; library code never logs-and-returns.
#pragma once

#include <stdexcept>
#include <string>

namespace oe3d {

// Base of every oe3d error. what() is one line, naming the file (where there is one) and the
// problem, e.g. "views/cup_1.pcd: DATA binary: expected 61440 bytes, file has 1200".
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A parameter that cannot work: a zero or negative voxel size, an unknown method name, an
// absurd image width. A usage error: exit code 2 from the command line.
class InvalidArgument : public Error {
  public:
    using Error::Error;
};

// Data that cannot be used: a cloud with too few points for the pipeline, a NaN-only cloud,
// a dataset without instances where an instance split was asked. Exit code 1.
class InvalidInput : public Error {
  public:
    using Error::Error;
};

// The operating system refused: a missing file, a read or write that failed.
class IoError : public Error {
  public:
    using Error::Error;
};

// A file exists but its contents are not what its format says: a truncated binary block,
// a header that disagrees with the data, a memory file from a newer schema.
class FormatError : public Error {
  public:
    using Error::Error;
};

// Another process holds the resource (e.g. the memory file's write lock) past the timeout.
class BusyError : public Error {
  public:
    using Error::Error;
};

}  // namespace oe3d
