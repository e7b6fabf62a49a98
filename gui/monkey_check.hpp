// The identities the GUI monkey checks after every action (issue 21): undo all gives back the
// scene as it was loaded, redo all returns to the current scene, and save + open gives the same
// scene (or Save refuses a scene the loader would reject and writes nothing). Shared by the model
// monkey (tests/gui/test_gui_monkey.cpp) and the window monkey (autorvo-gui --monkey), so both
// check the same thing. Works on a copy of the editor: the document, its history and the merge
// state of a drag are left alone.
#pragma once
#include <string>

#include "engine/core/scene.hpp"
#include "gui/editor_model.hpp"

namespace arvo::gui {

/// "" when the scenes are equal field by field, bit for bit (so -0 differs from 0, which the
/// JSON cannot tell), else the first field that differs. `path` is not compared.
std::string sceneDifference(const Scene& a, const Scene& b);

struct IdentityCheck {
  std::string error;   ///< "" when every identity holds
  bool saved = false;  ///< the scene was valid, so save + open was checked (else Save refused)
  int undo_steps = 0;  ///< steps undone to reach the loaded scene
};

/// `loaded`: the editor's scene right after its last open/new (both JSON and structure are
/// compared). `scratch`: a file the check may write and delete.
IdentityCheck checkIdentities(const Editor& editor, const Scene& loaded, const std::string& scratch);

}  // namespace arvo::gui
