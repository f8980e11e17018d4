// Momenta — the CAN message catalogue: message structs in SI units and their codec.
//
// The bus interface of a Momenta controller (protocol/README.md has the id map,
// scales and the configuration protocol; protocol/momenta.dbc describes the same
// frames for tools, with the default IdMap). Classic CAN (8-byte) layouts carry one joint
// per frame; CAN FD layouts carry all joints (up to kMaxJoints) in one frame.
//
//   in  (drives -> controller): JointState (classic, one per joint), JointStatesFd
//   out (controller -> drives): JointCommand (classic, one per joint), JointCommandsFd
//   out (reports):              CollisionEvent, ResidualBlock (ResidualLo/Hi), ResidualStreamFd,
//                               EnergyResidual, Status (= heartbeat, carries the fault word),
//                               BusBudget (with each Status: the node's bus load and the
//                               CollisionEvent's worst-case response time, bus_budget.h)
//   config:                     ConfigWrite (in) -> ConfigAck (out)
//
// This header only gathers the parts, one per concern:
//   ids.h              id map, message offsets, identify()
//   codes.h            codes carried in frames (event level, drive mode, controller mode, ...)
//   generated_codec.h  message structs <Name>T<S> + encode/decode, generated from momenta.dbc
//                      by momenta-can-codegen (protocol/regenerate.sh)
//   codec_support.h    frame writer/reader and the checks every decode makes
//   codec_rules.h      consistency rules beyond the layout (CollisionEvent)
//   config_protocol.h  ConfigWrite parameters, range table, check and ack
//   sequence.h         sequence counters (sender and receiver)
//   platform_faults.h  platform fault bits 16..31 of Status.fault_word
//
// encode(msg, frame, ids) and decode(frame, msg, ids) return a CodecResult {status, message,
// signal, reason} (static strings). Both are all-or-nothing: on failure the output (frame or
// message) is left untouched. encode range-checks every field (out of range -> error, never
// wrapped or clipped); decode rejects a frame with the wrong id/format/length, any raw count
// outside its signal's range, inconsistent fields, and any reserved or unused bit set.
// Header-only, no heap, no exceptions, no RTTI, no libm; -Wconversion clean.
#pragma once

#include <momenta/protocol/codec_rules.h>
#include <momenta/protocol/codec_support.h>
#include <momenta/protocol/codes.h>
#include <momenta/protocol/config_protocol.h>
#include <momenta/protocol/generated_codec.h>
#include <momenta/protocol/ids.h>
#include <momenta/protocol/platform_faults.h>
#include <momenta/protocol/sequence.h>
#include <momenta/protocol/signal.h>
