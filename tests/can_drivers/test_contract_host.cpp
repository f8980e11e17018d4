// The CanPort contract against the backends every host has: fake and loopback.
#include "contract_backends.h"

MOMENTA_CAN_CONTRACT_TESTS(FakeCanPortContract, momenta_test::FakeBackend)
MOMENTA_CAN_CONTRACT_TESTS(LoopbackCanBusContract, momenta_test::LoopbackBackend)
