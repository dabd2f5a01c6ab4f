// The inspector: the selected node's type, label, issues and parameters with the widgets and ranges the
// registry declares; with no single node selected, a summary of the graph. It keeps no state of its own:
// everything it shows is the document's.
#pragma once
#include "core/model/registry.hpp"
#include "editor/layout.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class InspectorPanel {
 public:
  InspectorPanel(Document& doc, const Selection& selected, const BuildState& build, Log& log)
      : doc_(doc), selected_(selected), build_(build), log_(log) {}
  void draw(const Rect& r);

 private:
  void draw_summary();
  void draw_type_box(int id, const Node& n, const NodeType* t);
  void draw_param(int id, const Node& n, const ParamDesc& p);
  void draw_node_info(int id, const NodeType& t);

  Document& doc_;
  const Selection& selected_;
  const BuildState& build_;
  Log& log_;
  int type_box_logged_ = -1;  // the node whose type box width was last printed
};

}  // namespace relief::editor
