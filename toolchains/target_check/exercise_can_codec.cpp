// Target check for the generated CAN codec (protocol generated_codec.h): every
// message struct instantiated in the target's scalar (MOMENTA_SCALAR: float on cortex-m4f),
// filled from volatile inputs, encoded, decoded back and read out to a volatile sink. The
// build proves the codec compiles with product flags and, on cortex-m4f, links no software
// double arithmetic (check_elf.cmake): scales and offsets are S constants, rounding and range
// checks run in S and int64.
#include <momenta/protocol/catalogue.h>

namespace {

namespace can = momenta::can;
using S = MOMENTA_SCALAR;

volatile S g_value[4];
volatile int g_count;
volatile int g_sink_int;
volatile S g_sink;

S in(int i) { return g_value[i & 3]; }

template <class Msg>
void round_trip(const Msg& m) {
  can::CanFrame f;
  Msg back;
  const can::CodecResult e = can::encode(m, f);
  const can::CodecResult d = can::decode(f, back);
  g_sink_int = static_cast<int>(e.status) + static_cast<int>(d.status) + static_cast<int>(f.data[0]);
}

}  // namespace

int main() {
  const int n = g_count;
  can::JointStateT<S> js;
  js.joint = n & 7;
  js.q_rad = in(0);
  js.qd_rad_s = in(1);
  js.effort = in(2);
  round_trip(js);
  can::JointStatesFdT<S> jsf;
  jsf.joint_count = 1 + (n & 7);
  for (int j = 0; j < can::kMaxJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    jsf.q_rad[u] = in(j);
    jsf.qd_rad_s[u] = in(j + 1);
    jsf.effort[u] = in(j + 2);
  }
  round_trip(jsf);
  can::JointCommandT<S> jc;
  jc.tau_Nm = in(0);
  jc.q_ref_rad = in(1);
  round_trip(jc);
  can::JointCommandsFdT<S> jcf;
  for (int j = 0; j < can::kMaxJoints; ++j) {
    jcf.tau_Nm[static_cast<std::size_t>(j)] = in(j);
    jcf.q_ref_rad[static_cast<std::size_t>(j)] = in(j + 1);
  }
  round_trip(jcf);
  can::ResidualBlockT<S> rb;
  rb.high = (n & 1) != 0;
  for (std::size_t i = 0; i < 4; ++i) rb.r_Nm[i] = in(static_cast<int>(i));
  round_trip(rb);
  can::ResidualStreamFdT<S> rs;
  rs.sigma_W = in(3);
  for (std::size_t j = 0; j < 8; ++j) rs.r_Nm[j] = in(static_cast<int>(j));
  round_trip(rs);
  can::EnergyResidualT<S> er;
  er.sigma_W = in(2);
  round_trip(er);
  round_trip(can::CollisionEventT<S>{});
  round_trip(can::StatusT<S>{});
  round_trip(can::BusBudgetT<S>{});
  can::ConfigWriteT<S> cw;
  cw.value = in(1);
  round_trip(cw);
  can::ConfigAckT<S> ca;
  ca.value = in(0);
  round_trip(ca);
  g_sink = js.q_rad + jsf.effort[7] + rb.r_Nm[3] + rs.sigma_W;
  return 0;
}
