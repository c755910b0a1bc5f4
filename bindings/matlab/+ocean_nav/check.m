function check(status, functionName)
%OCEAN_NAV.CHECK Raises an error unless STATUS is OCEAN_NAV_STATUS_OK (0).
%   The error identifier is 'ocean_nav:NAME' (NAME from ocean_nav.status_names, e.g.
%   'ocean_nav:ON_LAND'); the message is the library's own (ocean_nav_last_error).
if status == 0
    return
end
names = ocean_nav.status_names();
if status >= 0 && status < numel(names)
    name = names{double(status) + 1};
else
    name = 'UNKNOWN';
end
message = ocean_nav.last_error();
if isempty(message)
    message = [functionName ': ' calllib('ocean_nav', 'ocean_nav_status_str', int32(status))];
end
error(['ocean_nav:' name], '%s (status %d, %s)', message, double(status), name);
end
