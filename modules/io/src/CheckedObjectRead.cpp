#include "CheckedObjectRead.h"

#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/poses/CPosePDF.h>
#include <mrpt/rtti/CObject.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace locus::detail
{
namespace
{
constexpr std::uint8_t kEndFlag = 0x88;  // CArchive's SERIALIZATION_END_FLAG

std::int32_t littleEndianInt32(std::string_view b)
{
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; i--) v = (v << 8) | static_cast<std::uint8_t>(b[i]);
    std::int32_t s;
    std::memcpy(&s, &v, sizeof s);
    return s;
}

const mrpt::rtti::TRuntimeClassId* registeredClass(const std::string& name)
{
    return mrpt::rtti::findRegisteredClass(name);
}

bool isClass(const ObjectHeader& h, const mrpt::rtti::TRuntimeClassId* id)
{
    return registeredClass(h.className) == id;
}

/// CActionRobotMovement2D versions 2-7 store int32 estimationMethod first; for any method but
/// emOdometry (0) the next object is the pose PDF, which MRPT assigns to a deepcopy_poly_ptr.
void checkRobotMovement2D(GzInputStream& in, std::size_t offset, const ObjectHeader& h)
{
    if (h.version < 2 || h.version > 7) return;  // MRPT throws on its own for these
    const std::string_view method = in.peek(offset + h.size + 4).substr(offset + h.size);
    if (method.size() < 4 || littleEndianInt32(method) == 0) return;
    const auto pdf = peekObjectHeader(in, offset + h.size + 4);
    if (!pdf) return;  // malformed or cut short: CArchive throws reading it
    const auto* id = registeredClass(pdf->className);
    if (!id || !id->derivedFrom(CLASS_ID(mrpt::poses::CPosePDF)))
        throw std::runtime_error("CActionRobotMovement2D stores '" + pdf->className +
                                 "' where its pose PDF should be");
}

mrpt::serialization::CSerializable::Ptr readActionCollection(GzInputStream& in,
                                                             mrpt::serialization::CArchive& arch,
                                                             const ObjectHeader& h)
{
    if (h.version != 0)
        throw std::runtime_error("CActionCollection of unknown serialization version " +
                                 std::to_string(h.version));
    std::string skip(h.size, '\0');
    arch.ReadBuffer(skip.data(), skip.size());
    std::uint32_t n = 0;
    arch >> n;
    auto actions = mrpt::obs::CActionCollection::Create();
    for (std::uint32_t i = 0; i < n; i++)
    {
        // A collection inside a collection is no action; refused before reading it, so that
        // nested ones cannot recurse here without bound.
        const auto entry = peekObjectHeader(in, 0);
        if (entry && isClass(*entry, CLASS_ID(mrpt::obs::CActionCollection)))
            throw std::runtime_error("CActionCollection entry #" + std::to_string(i) +
                                     " is an action collection, not an action");
        const auto object = readObjectChecked(in, arch);
        const auto action = std::dynamic_pointer_cast<mrpt::obs::CAction>(object);
        if (!action)
            throw std::runtime_error(
                "CActionCollection entry #" + std::to_string(i) + " is " +
                (object ? std::string("of class ") + object->GetRuntimeClass()->className
                        : std::string("a null object")) +
                ", not an action");
        actions->insert(*action);
    }
    if (!h.oldFormat)
    {
        std::uint8_t end = 0;
        arch >> end;
        if (end != kEndFlag)
            throw std::runtime_error("CActionCollection: end-of-object flag not found");
    }
    return actions;
}
}  // namespace

std::optional<ObjectHeader> peekObjectHeader(GzInputStream& in, std::size_t offset)
{
    const std::string_view first = in.peek(offset + 1).substr(offset);
    if (first.empty()) return std::nullopt;
    const auto lead = static_cast<std::uint8_t>(first[0]);
    ObjectHeader h;
    h.oldFormat = (lead & 0x80) == 0;
    const std::size_t nameLen = lead & 0x7F;
    const std::size_t nameAt = offset + (h.oldFormat ? 4 : 1);
    const std::string_view b = in.peek(nameAt + nameLen + 4);
    if (b.size() < nameAt + nameLen) return std::nullopt;
    if (h.oldFormat && b.substr(offset + 1, 3) != std::string_view("\0\0\0", 3))
        return std::nullopt;
    h.className = std::string(b.substr(nameAt, nameLen));
    if (!h.oldFormat && h.className == "nullptr")
    {
        h.size = 1 + nameLen;
        return h;
    }
    const std::size_t versionLen = h.oldFormat ? 4 : 1;
    if (b.size() < nameAt + nameLen + versionLen) return std::nullopt;
    const std::string_view v = b.substr(nameAt + nameLen, versionLen);
    h.version = h.oldFormat ? littleEndianInt32(v) : static_cast<std::int8_t>(v[0]);
    h.size = nameAt + nameLen + versionLen - offset;
    return h;
}

mrpt::serialization::CSerializable::Ptr readObjectChecked(GzInputStream& in,
                                                          mrpt::serialization::CArchive& arch)
{
    if (const auto h = peekObjectHeader(in, 0))
    {
        if (isClass(*h, CLASS_ID(mrpt::obs::CActionCollection)))
            return readActionCollection(in, arch, *h);
        if (isClass(*h, CLASS_ID(mrpt::obs::CActionRobotMovement2D)))
            checkRobotMovement2D(in, 0, *h);
    }
    return arch.ReadObject();
}

}  // namespace locus::detail
