// Compile-only: ControllerNode instantiated for the shipped robots under the product flags.
#include <momenta/platform/controller/controller_node.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

template class momenta::controller::ControllerNode<momenta::robots::panda, double>;
template class momenta::controller::ControllerNode<momenta::robots::ur5, double>;
template class momenta::controller::ControllerNode<momenta::robots::planar2r, double>;
template class momenta::controller::ControllerNode<momenta::robots::panda, float>;
