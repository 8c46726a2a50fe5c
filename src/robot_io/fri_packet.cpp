#include "reldyn/robot_io/fri_packet.hpp"

#include "wire.hpp"

namespace reldyn::robot {

namespace {

using Reader = wire::WireReader<wire::ByteOrder::little>;
using Writer = wire::WireWriter<wire::ByteOrder::little>;

constexpr std::size_t kHeaderBytes = 8;

// The field lists, in wire order. `Io` is a Reader (P non-const) or a Writer (P const).
template <class Io, class P>
void krl_fields(Io& io, P& krl) {
  io(krl.reals);
  io(krl.ints);
  io(krl.bools);
  io.padding(2);
}

template <class Io, class P>
void measurement_fields(Io& io, P& m) {
  krl_fields(io, m.krl);
  auto& s = m.interface;
  io(s.timestamp_s); io(s.state); io(s.quality);
  io(s.measurement_period_s); io(s.command_period_s); io(s.safety_limits);
  io(s.answer_rate); io(s.latency_s); io(s.jitter_s); io(s.miss_rate); io(s.miss_counter);
  auto& r = m.robot;
  io(r.power); io(r.control); io(r.error); io(r.warning); io(r.temperature);
  auto& d = m.data;
  io(d.measured_joint_position); io(d.measured_frame);
  io(d.commanded_joint_position); io(d.joint_position_offset);
  io(d.commanded_frame); io(d.frame_offset);
  io(d.measured_torque); io(d.external_torque); io(d.external_wrench);
  io(d.jacobian); io(d.mass_matrix); io(d.gravity);
}

template <class Io, class P>
void command_fields(Io& io, P& c) {
  krl_fields(io, c.krl);
  io(c.flags);
  io(c.joint_position); io(c.frame); io(c.joint_torque); io(c.tcp_wrench);
  io(c.joint_stiffness); io(c.joint_damping); io(c.cartesian_stiffness); io(c.cartesian_damping);
}

struct MeasurementType {
  using Packet = FriMeasurement;
  static constexpr std::uint16_t id = kFriMeasurementId;
  static constexpr std::size_t bytes = kFriMeasurementBytes;
  template <class Io, class P>
  static void fields(Io& io, P& p) { measurement_fields(io, p); }
};

struct CommandType {
  using Packet = FriCommand;
  static constexpr std::uint16_t id = kFriCommandId;
  static constexpr std::size_t bytes = kFriCommandBytes;
  template <class Io, class P>
  static void fields(Io& io, P& p) { command_fields(io, p); }
};

template <class Type>
std::size_t encode_packet(const typename Type::Packet& packet, std::uint8_t* out, std::size_t capacity) {
  if (capacity < Type::bytes) return 0;
  Writer io(out, Type::bytes);
  io(packet.header.send_sequence); io(packet.header.reflected_sequence);
  io(static_cast<std::uint16_t>(Type::bytes)); io(Type::id);
  Type::fields(io, packet);
  return io.overflowed() ? 0 : io.offset();
}

// Size and id first, so that a packet of the other direction or version is named as such.
template <class Type>
DecodeStatus check_framing(const std::uint8_t* data, std::size_t size) {
  if (size < kHeaderBytes) return DecodeStatus::truncated;
  if (wire::load<wire::ByteOrder::little, std::uint16_t>(data + 6) != Type::id) return DecodeStatus::wrong_id;
  if (size < Type::bytes) return DecodeStatus::truncated;
  if (size > Type::bytes) return DecodeStatus::oversized;
  if (wire::load<wire::ByteOrder::little, std::uint16_t>(data + 4) != Type::bytes) return DecodeStatus::wrong_size_field;
  return DecodeStatus::ok;
}

template <class Type>
DecodeStatus decode_packet(const std::uint8_t* data, std::size_t size, typename Type::Packet& out) {
  const DecodeStatus framing = check_framing<Type>(data, size);
  if (framing != DecodeStatus::ok) return framing;
  typename Type::Packet packet;
  Reader io(data, size);
  std::uint16_t size_field = 0, id = 0;
  io(packet.header.send_sequence); io(packet.header.reflected_sequence); io(size_field); io(id);
  Type::fields(io, packet);
  if (io.status() == DecodeStatus::ok) out = packet;
  return io.status();
}

}  // namespace

const char* to_string(FriState state) {
  constexpr const char* kNames[] = {"off", "monitor", "command"};
  return is_known(state) ? kNames[static_cast<int>(state)] : "invalid";
}

const char* to_string(FriQuality quality) {
  constexpr const char* kNames[] = {"unacceptable", "bad", "ok", "perfect"};
  return is_known(quality) ? kNames[static_cast<int>(quality)] : "invalid";
}

const char* to_string(FriControl control) {
  constexpr const char* kNames[] = {"other", "joint position", "Cartesian impedance", "joint impedance"};
  return is_known(control) ? kNames[static_cast<int>(control)] : "invalid";
}

std::size_t encode(const FriMeasurement& packet, std::uint8_t* out, std::size_t capacity) {
  return encode_packet<MeasurementType>(packet, out, capacity);
}

std::size_t encode(const FriCommand& packet, std::uint8_t* out, std::size_t capacity) {
  return encode_packet<CommandType>(packet, out, capacity);
}

DecodeStatus decode(const std::uint8_t* data, std::size_t size, FriMeasurement& out) {
  return decode_packet<MeasurementType>(data, size, out);
}

DecodeStatus decode(const std::uint8_t* data, std::size_t size, FriCommand& out) {
  return decode_packet<CommandType>(data, size, out);
}

}  // namespace reldyn::robot
