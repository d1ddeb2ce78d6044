//! kestrel-policies: parameterised controllers for kestrel's tasks.
