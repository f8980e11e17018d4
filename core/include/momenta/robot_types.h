// Momenta — the joint-space types every core class templated on <Robot, S> works in, stated
// once: the joint vector and matrix of the generated model in the scalar S, and its number
// of joints.
//
//   template <class Robot, class S = double>
//   class MomentumResidual {
//    public:
//     MOMENTA_ROBOT_TYPES(Robot, S);   // Vector, Matrix, kDof
//     struct Params { Vector gain_per_s = Vector::Zero(); ... };
//
// Why a macro: the names must be members of each class (its Params, its signatures and its
// users say `Vector`, `X<Robot>::Vector`, `kDof`), and C++ does not look up unqualified names
// in a base that depends on the template arguments; a base would need one using-declaration
// per name again in every class. Types a class alone uses (Jacobian, Vector6, ...) it states
// itself, after this line.
#pragma once

// Member declarations for a class templated on a generated model `Robot` (robots/<ID>.h)
// and a scalar `S` (double, float, momenta::Fixed):
//   Vector  Robot::Vector<S>, the kDof-vector of joint quantities (q, q̇, τ, gains per joint)
//   Matrix  Robot::Matrix<S>, kDof x kDof (M(q), gradients)
//   kDof    Robot::kDof, the number of joints
// Ends without a ';' so that the use site reads as a declaration: MOMENTA_ROBOT_TYPES(R, S);
#define MOMENTA_ROBOT_TYPES(Robot, S)                \
  using Vector = typename Robot::template Vector<S>; \
  using Matrix = typename Robot::template Matrix<S>; \
  static constexpr int kDof = Robot::kDof
