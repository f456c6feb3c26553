#pragma once
// Writes that never leave a half-written file behind, and never lose the previous one: the bytes go
// to a new temporary file beside the target (a unique name, created exclusively, so two threads or
// processes never share one), are fsync'ed, the temporary is renamed over the target, and the
// directory is fsync'ed. A process killed at any point leaves the target either as it was or
// complete (a killed process may leave its `<target>.tmp-*` file behind; nothing reads those).
#include <functional>
#include <ostream>
#include <string>

namespace sonarmap::io {

// Calls `write` with a stream to a temporary file, then replaces `path` with it. On any failure the
// temporary is removed, `path` is left as it was, and std::runtime_error names the file.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// For libraries that write by file name (OpenVDB, OctoMap, libpng): `write` gets the temporary's
// name (an empty file that `write` may truncate and fill).
void writeFileAtomicallyByName(const std::string& path, const std::function<void(const std::string&)>& write);

// For commands that work a long time before they write: throws std::runtime_error naming `dir`
// unless it is a writable directory or could be created as one (its nearest existing ancestor is
// a writable directory). Creates nothing, so a run that fails later leaves no empty folder behind.
void checkOutputDirectory(const std::string& dir);

}  // namespace sonarmap::io
