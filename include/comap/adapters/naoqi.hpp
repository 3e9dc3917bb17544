/// @file
/// ValueTraits for the NAOqi SDK's value types: AL::ALValue (NAOqi <= 2.1 C++ SDK) and
/// qi::AnyValue / qi::AnyReference (libqi, NAOqi >= 2.5), each defined when its header is found.
/// Without an SDK this header only brings in naoqi_convert.hpp, naoqi_scanner.hpp and naoqi_walk.hpp.
/// Nothing else in comap includes it.
#pragma once

#include <comap/adapters/naoqi_convert.hpp>
#include <comap/adapters/naoqi_scanner.hpp>
#include <comap/adapters/naoqi_walk.hpp>

#include <cstddef>
#include <string>

#if __has_include(<alvalue/alvalue.h>)
#include <alvalue/alvalue.h>

namespace comap::naoqi {

/// AL::ALValue: arrays, int and float numbers, strings (alvalue/alvalue.h). Accessors throw
/// AL::ALError on misuse; the parser checks kinds first and catches anything else.
template <> struct ValueTraits<AL::ALValue> {
  static ValueKind kind(const AL::ALValue& value) {
    if (value.isArray()) return ValueKind::kList;
    if (value.isInt() || value.isFloat()) return ValueKind::kNumber;
    if (value.isString()) return ValueKind::kString;
    return ValueKind::kOther;
  }
  static std::size_t size(const AL::ALValue& value) { return value.getSize(); }
  static const AL::ALValue& at(const AL::ALValue& value, std::size_t index) {
    return value[static_cast<int>(index)];
  }
  static double number(const AL::ALValue& value) {
    return value.isInt() ? static_cast<double>(static_cast<int>(value)) : static_cast<double>(static_cast<float>(value));
  }
  static std::string text(const AL::ALValue& value) { return static_cast<const std::string&>(value); }
};

}  // namespace comap::naoqi
#endif

#if __has_include(<qi/anyvalue.hpp>)
#include <qi/anyvalue.hpp>

namespace comap::naoqi {

/// qi::AnyReference: lists and tuples, ints and floats, strings (qi/type/detail/anyreference.hpp).
/// ALMemory's lists hold dynamic elements: each is unwrapped with content() before use.
template <> struct ValueTraits<qi::AnyReference> {
  static qi::AnyReference unwrapped(qi::AnyReference reference) {
    while (reference.isValid() && reference.kind() == qi::TypeKind_Dynamic) reference = reference.content();
    return reference;
  }
  static ValueKind kind(const qi::AnyReference& reference) {
    const qi::AnyReference value = unwrapped(reference);
    if (!value.isValid()) return ValueKind::kOther;
    switch (value.kind()) {
      case qi::TypeKind_List:
      case qi::TypeKind_Tuple: return ValueKind::kList;
      case qi::TypeKind_Int:
      case qi::TypeKind_Float: return ValueKind::kNumber;
      case qi::TypeKind_String: return ValueKind::kString;
      default: return ValueKind::kOther;
    }
  }
  static std::size_t size(const qi::AnyReference& reference) { return unwrapped(reference).size(); }
  static qi::AnyReference at(const qi::AnyReference& reference, std::size_t index) {
    qi::AnyReference list = unwrapped(reference);
    return unwrapped(list[static_cast<int>(index)]);
  }
  static double number(const qi::AnyReference& reference) { return unwrapped(reference).toDouble(); }
  static std::string text(const qi::AnyReference& reference) { return unwrapped(reference).toString(); }
};

/// qi::AnyValue, as ALMemory's getData and the LandmarkDetected signal deliver it: read through
/// its reference; its elements are qi::AnyReference.
template <> struct ValueTraits<qi::AnyValue> {
  using Reference = ValueTraits<qi::AnyReference>;
  static ValueKind kind(const qi::AnyValue& value) { return Reference::kind(value.asReference()); }
  static std::size_t size(const qi::AnyValue& value) { return Reference::size(value.asReference()); }
  static qi::AnyReference at(const qi::AnyValue& value, std::size_t index) {
    return Reference::at(value.asReference(), index);
  }
  static double number(const qi::AnyValue& value) { return Reference::number(value.asReference()); }
  static std::string text(const qi::AnyValue& value) { return Reference::text(value.asReference()); }
};

}  // namespace comap::naoqi
#endif
