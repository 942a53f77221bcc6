#pragma once
/// One inherited state attribute or mode and OSG's rule for inheriting it
/// (osg::State::pushAttributeList / pushModeList): a parent's OVERRIDE wins
/// unless the child is PROTECTED; an INHERIT mode changes nothing. Every
/// frame of state extraction keeps (core/scene/extract.cpp, extract_units.cpp,
/// not_traced.cpp) is made of these.
#include <osg/StateSet>

namespace specula {

struct StateSlot {
    const osg::StateAttribute* attr = nullptr;
    bool on = false;         // for modes
    unsigned int flags = 0;  // OVERRIDE / PROTECTED bits of the value that set it
    bool set = false;
};

inline bool childWins(const StateSlot& parent, unsigned int childValue) {
    if (!parent.set) return true;
    const bool parentOverrides = (parent.flags & osg::StateAttribute::OVERRIDE) != 0;
    const bool childProtected = (childValue & osg::StateAttribute::PROTECTED) != 0;
    return !parentOverrides || childProtected;
}

inline void applyAttribute(StateSlot& slot, const osg::StateSet::RefAttributePair* pair) {
    if (!pair || !pair->first.valid()) return;
    if (!childWins(slot, pair->second)) return;
    slot.attr = pair->first.get();
    slot.flags = pair->second;
    slot.set = true;
}

inline void applyMode(StateSlot& slot, unsigned int value) {
    if (value & osg::StateAttribute::INHERIT) return;
    if (!childWins(slot, value)) return;
    slot.on = (value & osg::StateAttribute::ON) != 0;
    slot.flags = value;
    slot.set = true;
}

}  // namespace specula
