#include "point_push/ros/parameters.h"

#include <ros/console.h>
#include <ros/param.h>

namespace point_push {

XmlRpc::XmlRpcValue privateParameters(const ros::NodeHandle& private_nh) {
  XmlRpc::XmlRpcValue all;
  if (!ros::param::get(private_nh.getNamespace(), all) ||
      all.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    all = XmlRpc::XmlRpcValue();
    all.begin();  // makes it an empty struct
  }
  return all;
}

std::string checkKnown(const XmlRpc::XmlRpcValue& all, const std::set<std::string>& known) {
  if (all.getType() != XmlRpc::XmlRpcValue::TypeStruct) return "";
  XmlRpc::XmlRpcValue copy = all;  // begin()/end() are non-const in XmlRpc++
  for (const auto& member : copy) {
    if (known.count(member.first) == 0) {
      std::string names;
      for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
      return member.first + ": unknown parameter (known: " + names + ")";
    }
  }
  return "";
}

namespace {
// operator[] is non-const in XmlRpc++.
XmlRpc::XmlRpcValue member(const XmlRpc::XmlRpcValue& all, const std::string& name) {
  XmlRpc::XmlRpcValue copy = all;
  return copy[name];
}
bool has(const XmlRpc::XmlRpcValue& all, const std::string& name) {
  return all.getType() == XmlRpc::XmlRpcValue::TypeStruct && all.hasMember(name);
}
bool number(const XmlRpc::XmlRpcValue& v, double* value) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    *value = static_cast<double>(XmlRpc::XmlRpcValue(v));
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    *value = static_cast<int>(XmlRpc::XmlRpcValue(v));
  } else {
    return false;
  }
  return true;
}
}  // namespace

std::string readDouble(const XmlRpc::XmlRpcValue& all, const std::string& name, double* value) {
  if (!has(all, name)) return "";
  if (!number(member(all, name), value)) return name + ": must be a number";
  return "";
}

std::string readInt(const XmlRpc::XmlRpcValue& all, const std::string& name, int* value) {
  if (!has(all, name)) return "";
  XmlRpc::XmlRpcValue v = member(all, name);
  if (v.getType() != XmlRpc::XmlRpcValue::TypeInt) return name + ": must be an integer";
  *value = static_cast<int>(v);
  return "";
}

std::string readBool(const XmlRpc::XmlRpcValue& all, const std::string& name, bool* value) {
  if (!has(all, name)) return "";
  XmlRpc::XmlRpcValue v = member(all, name);
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) return name + ": must be true or false";
  *value = static_cast<bool>(v);
  return "";
}

std::string readString(const XmlRpc::XmlRpcValue& all, const std::string& name,
                       std::string* value) {
  if (!has(all, name)) return "";
  XmlRpc::XmlRpcValue v = member(all, name);
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString) return name + ": must be a string";
  *value = static_cast<std::string>(v);
  return "";
}

std::string readDoubles(const XmlRpc::XmlRpcValue& all, const std::string& name,
                        std::vector<double>* value, int size) {
  if (!has(all, name)) return "";
  XmlRpc::XmlRpcValue v = member(all, name);
  const std::string shape =
      size > 0 ? "a list of " + std::to_string(size) + " numbers" : "a list of numbers";
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) return name + ": must be " + shape;
  if (size > 0 && v.size() != size) return name + ": must be " + shape;
  std::vector<double> out(static_cast<size_t>(v.size()));
  for (int i = 0; i < v.size(); ++i) {
    if (!number(v[i], &out[static_cast<size_t>(i)])) return name + ": must be " + shape;
  }
  *value = out;
  return "";
}

std::string readDoubleRows(const XmlRpc::XmlRpcValue& all, const std::string& name, int width,
                           const std::string& shape, std::vector<std::vector<double>>* rows) {
  if (!has(all, name)) return "";
  const XmlRpc::XmlRpcValue list = member(all, name);
  if (list.getType() != XmlRpc::XmlRpcValue::TypeArray)
    return name + ": must be a list of " + shape;
  std::vector<std::vector<double>> out;
  for (int i = 0; i < list.size(); ++i) {
    XmlRpc::XmlRpcValue row;
    row.begin();  // a struct holding the row, for readDoubles
    row["row"] = XmlRpc::XmlRpcValue(list)[i];
    std::vector<double> v;
    if (!readDoubles(row, "row", &v, width).empty())
      return name + "[" + std::to_string(i) + "]: must be " + shape;
    out.push_back(v);
  }
  *rows = out;
  return "";
}

std::string firstError(std::initializer_list<std::string> errors) {
  for (const std::string& e : errors) {
    if (!e.empty()) return e;
  }
  return "";
}

ParameterField field(const std::string& name, double* value) {
  return {name,
          [name, value](const XmlRpc::XmlRpcValue& all) { return readDouble(all, name, value); }};
}
ParameterField field(const std::string& name, int* value) {
  return {name,
          [name, value](const XmlRpc::XmlRpcValue& all) { return readInt(all, name, value); }};
}
ParameterField field(const std::string& name, bool* value) {
  return {name,
          [name, value](const XmlRpc::XmlRpcValue& all) { return readBool(all, name, value); }};
}
ParameterField field(const std::string& name, std::string* value) {
  return {name,
          [name, value](const XmlRpc::XmlRpcValue& all) { return readString(all, name, value); }};
}
ParameterField field(const std::string& name, std::vector<double>* value, int size) {
  return {name, [name, value, size](const XmlRpc::XmlRpcValue& all) {
            return readDoubles(all, name, value, size);
          }};
}

std::string readFields(const XmlRpc::XmlRpcValue& all, const ParameterFields& fields) {
  std::set<std::string> known;
  for (const ParameterField& f : fields) known.insert(f.name);
  if (const std::string e = checkKnown(all, known); !e.empty()) return e;
  for (const ParameterField& f : fields) {
    if (const std::string e = f.read(all); !e.empty()) return e;
  }
  return "";
}

std::optional<Body> loadBodyParameter(const ros::NodeHandle& private_nh, const std::string& file,
                                      const std::string& name) {
  try {
    return Body::fromYamlFile(file);
  } catch (const Error& e) {
    // what() names the file and the field.
    ROS_FATAL_STREAM("bad parameter " << private_nh.getNamespace() << "/" << name << ": "
                                      << e.what());
    return std::nullopt;
  }
}

}  // namespace point_push
