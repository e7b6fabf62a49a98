// Parameter files: a JSON object mapping parameter-table names to values,
//   {"autorvo.a": 1.3, "autorvo.normalize": true, "autorvo.free_distance": "arc"}
// loaded by `--params FILE` (run, evaluate, calibrate, sweep) and by the GUI. Keys starting with
// '$' (e.g. "$comment", "$source") are notes for people and ignored. See docs/validation.md.
#pragma once
#include <string>
#include <vector>

#include "engine/core/params.hpp"
#include "engine/core/scene.hpp"

namespace arvo {

/// Applies the file's values on top of `params`. Reals and ints take JSON numbers (ints must be
/// whole), bools true/false, choices one of their strings; every value is range-checked by the
/// table. Throws InputErrors listing every problem with the file and JSON pointer ("/autorvo.a");
/// an unknown key names the nearest registered one. `params` is unchanged when it throws.
void applyParamFile(const std::string& path, ParamSet& params);
/// Same on text already read; `file` names the source in errors.
void applyParamJson(const std::string& text, const std::string& file, ParamSet& params);

/// A parameter file holding `keys` of `params` (all table entries when empty), with the notes
/// `comment` under "$comment" when not empty. Reads back with applyParamJson().
std::string paramFileJson(const ParamSet& params, const std::vector<std::string>& keys = {},
                          const std::string& comment = "");

}  // namespace arvo
