// codegen: what text from a URDF, a robot config or the command line may become in the
// generated header, and how it is written there (codegen/README.md "Names").
//
// Data never becomes code: names are checked against a grammar in the front end
// (urdf_chain.cpp, robot_config.cpp, main.cpp), and, as a second line of defence, every
// string the generator emits goes through exactly one of the two escapers below, one per
// output context (a C++ string literal, the text of a // comment).
#pragma once

#include <string>

namespace momenta::codegen {

// Longest URDF name accepted (links, joints, robot, root/tip, locked and config joints).
constexpr std::size_t kMaxNameLength = 128;

// URDF names: 1..kMaxNameLength characters of [A-Za-z0-9_.:/+-]. Nothing in that set can
// end a C++ string literal or a // comment, continue a line (\), start a trigraph (?) or
// an escape. false + a reason ("is empty", "is 200 characters long (at most 128)",
// "contains '\n' (byte 0x0a) at position 5; allowed: ...") otherwise.
bool valid_name(const std::string& name, std::string& why);

// --name: a C++ identifier [A-Za-z_][A-Za-z0-9_]* of at most 64 characters, not a C++
// keyword or alternative token (C++20 ones included), not reserved (__ anywhere, _ followed
// by an upper-case letter), not a standard macro (NULL, EOF, errno, assert, offsetof) and not
// beginning with EIGEN_ or MOMENTA_ (macro prefixes). Names the header itself uses are
// checked on the generated text (identifier_used_elsewhere).
bool valid_header_id(const std::string& id, std::string& why);

// true when `id` occurs as an identifier token in `header` other than as its one struct
// name: comments and string/character literals are skipped.
bool identifier_used_elsewhere(const std::string& header, const std::string& id);

// `text` as a C++ string literal with its quotes: \" \\ and \? escaped (no trigraph),
// every byte outside printable ASCII as a three-digit octal escape (\012), which cannot
// swallow a following digit the way \x can.
std::string cpp_string_literal(const std::string& text);

// `text` made safe as the body of a // comment: printable ASCII except the backslash is
// kept; a backslash (which at the end of the line would continue the comment onto the next)
// and every other byte become the text \xHH.
std::string cpp_comment_text(const std::string& text);

// A name for an error message: cpp_string_literal's escaping inside single quotes, so a
// hostile name cannot move the terminal's cursor or fake a second message line.
std::string display_name(const std::string& name);

}  // namespace momenta::codegen
