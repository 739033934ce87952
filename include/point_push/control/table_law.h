// The feedback table's law (thesis Sec. 4.2): phi = u(box pose relative to the goal), interpolated
// in the table (decide(), push_controller.h), with a cursor that starts each walk from the previous
// query's cell.
#pragma once

#include "point_push/control/feedback_table.h"
#include "point_push/control/push_law.h"

namespace point_push {

class TableLaw : public PushLaw {
 public:
  /// Keeps a reference to `table`.
  TableLaw(const FeedbackTable& table, const PushControllerParams& p, const Eigen::Vector3d& goal);
  PushDecision decide(double t, const Eigen::Vector3d& box) override;
  void reset() override { cursor_ = FeedbackTable::Cursor(); }
  std::string name() const override { return "table"; }

 private:
  const FeedbackTable& table_;
  PushControllerParams p_;
  Eigen::Vector3d goal_;
  FeedbackTable::Cursor cursor_;
};

}  // namespace point_push
