// The one atomic file write every writer of the engine and the command uses (maps, frames,
// pictures, screenshots): a file is either its previous version or the complete new one, never a
// partial file, and no temporary file is left behind, also when the process is interrupted.
#pragma once

#include "engine/io/file_error.hpp"

#include <functional>
#include <string>

namespace occ {

// Calls write(tmpPath) with a fresh temporary path in path's directory (".NAME.tmp-PID-N",
// created with O_EXCL, so two writers, threads or processes, never share one), then renames it
// to path. On any exception the temporary file is removed and the exception propagates; path is
// untouched. SIGINT, SIGTERM, SIGHUP or SIGQUIT during the write (when their action is the
// default) remove the temporary file before the process ends as the signal says: an interrupted
// command leaves the previous file and nothing else. Throws FileError (message starting with
// path) when the directory is missing, path is a directory, or the rename fails.
void writeFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmpPath)>& write);

}  // namespace occ
