// The two strips around the tiled panels: the main menu bar, with the keyboard shortcuts it lists, and the
// status bar.
#pragma once
#include <cstddef>

#include "editor/layout.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class CanvasPanel;
class ComparePanel;
class FilesPanel;
class FitPanel;

// File (the files panel's), Edit (undo, redo and the canvas's clipboard) and View.
void draw_main_menu(Document& doc, const Selection& selected, FilesPanel& files, CanvasPanel& canvas,
                    ComparePanel& compare, FitPanel& fit, gl::RenderOptions& view);
// The document's title, the last reload's latency, the files watched and the status line.
void draw_status_bar(const Rect& r, const Document& doc, const Log& log, double last_reload_ms, size_t files_watched);

}  // namespace relief::editor
