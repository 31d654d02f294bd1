// Editing a tour where it is walked (occ view TOUR --edit, docs/viewer.md): hotspots added,
// moved and deleted, a node's start view and north set, undo and redo, and saving into the tour
// file so that only what was edited changes in its text (engine/author/yaml_patch.hpp). Free of
// any window: the viewer calls it and so do the tests.
//
// Angles are degrees in the node's panorama frame, as in the tour file, and are kept to
// hundredths of a degree (what the file gets). An edit that would make the tour invalid (a link
// to its own node or to no node, a hotspot outside its node's limits, an info hotspot without
// text) is refused: it returns the reason and changes nothing.
#pragma once

#include "engine/diag/diagnostic.hpp"
#include "engine/tour/lint.hpp"
#include "engine/tour/tour.hpp"

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace occ {

inline constexpr double kEditAngleStep = 0.01;  // degrees: edits are rounded to hundredths

// The north that makes a view direction the world's yaw 0: minus the view's yaw, wrapped to
// (-180, 180] (and rounded to kEditAngleStep).
double northFacing(double viewYaw);

class TourEditor {
 public:
  // Reads the tour file (TourError when it does not load: the diagnostics say why).
  explicit TourEditor(const std::string& path, const TourLoadOptions& options = {});
  // The same from text, as if read from `path` (save() writes to `path`).
  TourEditor(std::string text, const std::string& path, const TourLoadOptions& options = {});

  const Tour& tour() const { return tour_; }
  // A copy of the edited tour for the walkthrough (occ::Session::replaceTour).
  std::shared_ptr<const Tour> snapshot() const { return std::make_shared<const Tour>(tour_); }
  const std::string& path() const { return path_; }
  const std::string& text() const { return text_; }    // the file as last read or saved
  bool modified() const { return done_ != savedAt_; }  // edits not saved yet

  // ---- Edits: "" when done, else why not -------------------------------------------------
  // A link hotspot of `node` at (yaw, pitch) to the node `target` (an id); its id is
  // "to-TARGET" (with "-2", "-3"... when taken).
  std::string addLink(int node, double yaw, double pitch, const std::string& target);
  // An info hotspot; its id comes from the title ("info" when it has none), made unique.
  std::string addInfo(int node, double yaw, double pitch, const std::string& title,
                      const std::string& text);
  // Moves a hotspot (index into the node's hotspots). `merge`: part of the gesture of the
  // previous edit, when that moved the same hotspot (a drag is one undo step).
  std::string moveHotspot(int node, int hotspot, double yaw, double pitch, bool merge = false);
  std::string deleteHotspot(int node, int hotspot);
  // The node's own view (where the tour starts and a goto arrives) becomes `view`.
  std::string setStartView(int node, const Camera& view);
  // The node's north becomes northFacing(viewYaw): looking at viewYaw is looking north. The
  // node's hotspots placed from the positions turn with it.
  std::string setNorth(int node, double viewYaw);

  // The hotspot the last edit added or moved (-1 after a delete, undo or redo).
  int lastHotspot() const { return lastHotspot_; }
  // What the last edit, undo or redo did, for the screen ("added link 'to-kitchen' to 'hall'").
  const std::string& lastAction() const { return lastAction_; }

  bool canUndo() const { return done_ > 0; }
  bool canRedo() const { return done_ < int(steps_.size()); }
  // Undoes (redoes) one edit; false when there is none. The node it changed: changedNode().
  bool undo();
  bool redo();
  int changedNode() const { return changedNode_; }

  // ---- Saving ------------------------------------------------------------------------------
  struct SaveResult {
    bool saved = false;
    std::string error;                 // why nothing was written (saved false)
    std::vector<Diagnostic> problems;  // occ lint of the saved file
    int errors = 0, warnings = 0;
  };
  // Writes the edits into the file's text (patchedText), atomically, then lints the file.
  // The text is checked to load back as the edited tour before anything is written.
  SaveResult save(const LintOptions& lint = {});
  // The file's text with the edits in it; std::runtime_error when they cannot be placed or the
  // result would not load back as the edited tour.
  std::string patchedText() const;

 private:
  struct Step {
    int node = -1;
    TourNode before, after;
    std::string what;
    int hotspot = -1;  // the hotspot a move moved (merge), -1 for other edits
  };
  std::string commit(int node, TourNode after, std::string what, int hotspot, bool merge);
  std::string add(int node, Hotspot h, double yaw, double pitch, const char* kind);
  std::string checkPlace(const TourNode& n, double yaw, double pitch) const;
  std::string checkNode(int node) const;
  void adopt(std::string text);  // the file's text becomes `text`, loaded as the saved tour

  std::string path_;
  TourLoadOptions options_;
  std::string text_;
  Tour saved_, tour_;
  std::vector<Step> steps_;
  int done_ = 0, savedAt_ = 0;  // steps done; done_ when last saved (-1: unreachable)
  std::vector<std::set<std::string>> yawWritten_;  // per node: hotspot ids with a yaw key
  int lastHotspot_ = -1, changedNode_ = -1;
  std::string lastAction_;
};

}  // namespace occ
