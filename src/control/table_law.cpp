#include "point_push/control/table_law.h"

namespace point_push {

TableLaw::TableLaw(const FeedbackTable& table, const PushControllerParams& p,
                   const Eigen::Vector3d& goal)
    : table_(table), p_(p), goal_(goal) {}

PushDecision TableLaw::decide(double, const Eigen::Vector3d& box) {
  return point_push::decide(table_, p_, box, goal_, &cursor_);
}

}  // namespace point_push
