#include "reldyn/control/chain_task.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "reldyn/core/error.hpp"

namespace reldyn {

void Message::set(const char* format, ...) {
  va_list args;
  va_start(args, format);
  this->format(format, args);
  va_end(args);
}

void Message::format(const char* format, va_list args) { std::vsnprintf(text.data(), text.size(), format, args); }

namespace {

bool unit(const Vector3& v) { return all_finite(v) && std::abs(v.norm() - 1.0) < 1e-6; }

// The spot's position along the chain, and how far it lies from the marked face's centre line.
void locate(const ChainFixture& c, const Vector3& spot, double& along, double& offset) {
  along = (spot - c.gripped_end).dot(c.axis);
  offset = (spot - (c.gripped_end + along * c.axis + c.half_width * c.up)).norm();
}

}  // namespace

void check_fixture(const ChainFixture& c) {
  if (!all_finite(c.gripped_end)) throw Error("chain fixture: gripped_end must be finite");
  if (!unit(c.axis) || !unit(c.up)) throw Error("chain fixture: axis and up must be unit vectors");
  if (std::abs(c.axis.dot(c.up)) > 1e-6) throw Error("chain fixture: up must be perpendicular to the axis");
  if (!(c.length > 0.0 && c.half_width > 0.0 && c.max_spot_offset > 0.0 && c.lift >= 0.0) || !std::isfinite(c.length + c.lift))
    throw Error("chain fixture: length, half_width, max_spot_offset must be > 0 and lift >= 0");
  check_tip_load(c.load);
}

bool plan_chain_task(const ChainFixture& c, const Pose& base_A, const Matrix3& tool_axes, const Vector3& press,
                     const Vector3& grip_spot, const Vector3& clean_spot, TaskPlan& plan, Message& why) {
  double offset[2];
  const char* names[2] = {"gripping", "cleaning"};
  locate(c, grip_spot, plan.grip_along, offset[0]);
  locate(c, clean_spot, plan.clean_along, offset[1]);
  const double along[2] = {plan.grip_along, plan.clean_along};
  for (int i = 0; i < 2; ++i) {
    if (along[i] < 0.0 || along[i] > c.length) {
      why.set("plan: the %s spot is %.3f m along the chain, outside its %.3f m", names[i], along[i], c.length);
      return false;
    }
    if (offset[i] > c.max_spot_offset) {
      why.set("plan: the %s spot is %.1f mm off the chain's marked face (at most %.1f mm): the chain is not where the "
              "fixture holds it", names[i], 1e3 * offset[i], 1e3 * c.max_spot_offset);
      return false;
    }
  }
  if (plan.clean_along <= plan.grip_along) {
    why.set("plan: the cleaning spot (%.3f m) must lie farther along the chain than the gripping spot (%.3f m)",
            plan.clean_along, plan.grip_along);
    return false;
  }
  Pose grip_world;
  grip_world.rotation << -c.up, c.axis.cross(-c.up), c.axis;  // columns x, y, z of {2}
  grip_world.position = c.gripped_end + plan.grip_along * c.axis;
  const Pose world_in_base = inverse(base_A);
  plan.grip = world_in_base * grip_world;
  plan.up = world_in_base.rotation * c.up;
  plan.reference = plan.grip;
  plan.reference.position += c.lift * plan.up;
  plan.contact.rotation = tool_axes;
  plan.contact.position = (plan.clean_along - plan.grip_along) * Vector3::UnitZ() - c.half_width * press;
  plan.payload = c.load;
  plan.payload.com.z() -= plan.grip_along;
  return true;
}

}  // namespace reldyn
