#pragma once

namespace arvo {

/// `git describe --always --dirty --tags` at configure time (the project version outside git).
/// Kept in one generated source so a new commit recompiles one file, not every target.
const char* buildVersion();
/// CMAKE_BUILD_TYPE of this build ("RelWithDebInfo", "Debug", ...).
const char* buildType();

}  // namespace arvo
