// Momenta HAL — the special members every HAL interface declares (clock, CAN port, loop
// timer, absolute sleeper, loop body, report sink).
//
// An interface is never deleted through a pointer to it: it has no virtual destructor, so
// no deleting destructor and no operator delete is pulled into a bare-metal image. The
// destructor is protected instead (a `delete` through the interface does not compile), and
// so are the default and copy members: an implementation may be copied, the interface alone
// never is (no slicing). A base class cannot carry this: the destructor a derived class
// declares implicitly is public, so each interface states the four members itself, here
// written once.
#pragma once

// Use inside the interface's class body, as its last section (it opens `protected:`).
#define MOMENTA_HAL_INTERFACE_MEMBERS(Interface)    \
 protected:                                         \
  Interface() = default;                            \
  Interface(const Interface&) = default;            \
  Interface& operator=(const Interface&) = default; \
  ~Interface() = default
