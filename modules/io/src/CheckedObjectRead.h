#pragma once
// Internal: reads the next serialized object of a rawlog like CArchive::ReadObject(), but refuses
// the inputs on which MRPT 2.5.8's own deserialization dereferences a null pointer.
//
// MRPT 2.5.8 bug (the one place it is worked around): deepcopy_poly_ptr<T>::operator=(const T&)
// calls clone() on its argument without a null check. Two deserializers assign a freshly read
// object pointer to such a member, and that pointer is null when the stored object is "nullptr"
// or of another class (CArchive::ReadObject<T>() returns a failed dynamic_pointer_cast):
//  - CActionCollection::serializeFrom, for every action (found by fuzz_rawlog in CI);
//  - CActionRobotMovement2D::serializeFrom, versions 2-7, for the pose PDF stored when the
//    estimation method is not odometry.
// Both segfault instead of throwing. So an action collection is parsed here (its frame: header,
// version 0, uint32 count, the actions, end flag) with each action read as a generic object and
// checked, and before a CActionRobotMovement2D is handed to MRPT the header of its stored PDF is
// looked at (peeked, not consumed) and must name a CPosePDF class.
#include <mrpt/serialization/CArchive.h>
#include <mrpt/serialization/CSerializable.h>

#include <cstddef>
#include <optional>
#include <string>

#include "GzInputStream.h"

namespace locus::detail
{
/// The header CArchive writes before an object's data. New format: one byte 0x80 | name length,
/// the class name, an int8 version (none for "nullptr"), and the data end with the byte 0x88.
/// Format of MRPT before 0.5.5: a name-length byte < 0x80, three NULs, the name, an int32
/// version, no end byte.
struct ObjectHeader
{
    std::string className;
    int version = -1;      // -1 for "nullptr"
    std::size_t size = 0;  // bytes of the header itself
    bool oldFormat = false;
};

/// The header of the object starting `offset` bytes ahead in `in`, without consuming anything;
/// nullopt if the bytes are not a well-formed header or end first (CArchive then reports it).
std::optional<ObjectHeader> peekObjectHeader(GzInputStream& in, std::size_t offset);

/// CArchive::ReadObject() of the next object of `in` (through `arch`, an archive over `in`),
/// except that an input MRPT would crash on throws std::runtime_error saying what is wrong.
/// Everything else (MRPT's own exceptions, end of file) propagates as CArchive throws it.
mrpt::serialization::CSerializable::Ptr readObjectChecked(GzInputStream& in,
                                                          mrpt::serialization::CArchive& arch);

}  // namespace locus::detail
