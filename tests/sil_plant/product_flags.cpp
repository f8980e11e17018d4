// Compile-only check: the SIL plant headers build for every shipped robot under the
// product flags (momenta_product_flags: -Wall -Wextra -Werror -Wshadow, no exceptions, no
// RTTI), although the plant is host-only.
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#include <momenta/sim/plant/sensors.h>

template class momenta::sil::Plant<momenta::robots::panda>;
template class momenta::sil::Plant<momenta::robots::ur5>;
template class momenta::sil::Plant<momenta::robots::planar2r>;
template class momenta::sil::ContactSet<momenta::robots::panda>;
template class momenta::sil::ContactSet<momenta::robots::ur5>;
template class momenta::sil::ContactSet<momenta::robots::planar2r>;
template class momenta::sil::SensorModel<momenta::robots::panda>;
template class momenta::sil::SensorModel<momenta::robots::ur5>;
template class momenta::sil::SensorModel<momenta::robots::planar2r>;
