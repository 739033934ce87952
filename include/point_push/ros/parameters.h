// Typed, strict readers of a node's private parameters, shared by every node (doc/design.md,
// "Interfaces": every parameter is validated at start-up with a clear error naming it).
//
// ros::NodeHandle::getParam(int&) rounds a double (6.7 -> 7) and param() falls back to the
// default on a wrong type, silently either way; these read the raw XmlRpc value instead. Each
// reader returns "" (value set, or left alone when the parameter is absent) or
// "<name>: <what is wrong>".
#pragma once

#include <ros/node_handle.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"

namespace point_push {

/// Everything under the node's private namespace as one struct value (empty struct when none is
/// set).
XmlRpc::XmlRpcValue privateParameters(const ros::NodeHandle& private_nh);

/// "" if every member of `all` is in `known`, else "<name>: unknown parameter (known: ...)": a
/// typo would otherwise be silently ignored.
std::string checkKnown(const XmlRpc::XmlRpcValue& all, const std::set<std::string>& known);

/// A number (an integer where a double is expected is accepted; nothing else is converted).
std::string readDouble(const XmlRpc::XmlRpcValue& all, const std::string& name, double* value);
std::string readInt(const XmlRpc::XmlRpcValue& all, const std::string& name, int* value);
std::string readBool(const XmlRpc::XmlRpcValue& all, const std::string& name, bool* value);
std::string readString(const XmlRpc::XmlRpcValue& all, const std::string& name, std::string* value);
/// A list of numbers; with size > 0 it must have exactly that many.
std::string readDoubles(const XmlRpc::XmlRpcValue& all, const std::string& name,
                        std::vector<double>* value, int size = 0);

/// A list of rows of exactly `width` numbers each (e.g. [[1, 2, 3], [4, 5, 6]]); `shape` describes
/// a row for the messages: "<name>: must be a list of <shape>", "<name>[i]: must be <shape>".
std::string readDoubleRows(const XmlRpc::XmlRpcValue& all, const std::string& name, int width,
                           const std::string& shape, std::vector<std::vector<double>>* rows);

/// The first non-empty message of `errors`, or "".
std::string firstError(std::initializer_list<std::string> errors);

/// One private parameter of a node: its name and how it is read (one of the readers above, into
/// the field it sets). A node lists its parameters once, as a table of these: readFields() drives
/// the unknown-name check and the readers from it, so a parameter cannot be known but not read,
/// or read but refused as unknown.
struct ParameterField {
  std::string name;
  /// Reads parameter `name` of `all`: "" or "<name>: <what is wrong>".
  std::function<std::string(const XmlRpc::XmlRpcValue& all)> read;
};
using ParameterFields = std::vector<ParameterField>;

ParameterField field(const std::string& name, double* value);
ParameterField field(const std::string& name, int* value);
ParameterField field(const std::string& name, bool* value);
ParameterField field(const std::string& name, std::string* value);
/// A list of numbers (readDoubles; exactly `size` of them with size > 0).
ParameterField field(const std::string& name, std::vector<double>* value, int size);

/// checkKnown() against the fields' names, then each field's reader in table order: the first
/// message, or "" (every parameter given has been read).
std::string readFields(const XmlRpc::XmlRpcValue& all, const ParameterFields& fields);

/// The body file named by the node's parameter `name` (`file`), or nullopt after a
/// ROS_FATAL "bad parameter <ns>/<name>: <what is wrong with the file>".
std::optional<Body> loadBodyParameter(const ros::NodeHandle& private_nh, const std::string& file,
                                      const std::string& name = "body_file");

}  // namespace point_push
