function options = netcdf_options(varargin)
%OCEAN_NAV.NETCDF_OPTIONS The default NetCDF options (auto-detected convention and variables,
%the surface, the whole file, native resolution, strict time span) with name-value overrides:
%   options = ocean_nav.netcdf_options('south_deg', 44, 'north_deg', 45, 'u_variable', 'u_sur');
%The variable-name fields take text (at most 63 characters).
ocean_nav.load();
out = libstruct('OceanNavNetcdfOptions');
status = calllib('ocean_nav', 'ocean_nav_netcdf_options_default', out);
ocean_nav.check(status, 'ocean_nav_netcdf_options_default');
options = get(out);
names = {'u_variable', 'v_variable', 'time_variable', 'lon_variable', 'lat_variable'};
for k = 1:2:numel(varargin)
    if any(strcmp(varargin{k}, names)) && (ischar(varargin{k + 1}) || isstring(varargin{k + 1}))
        text = char(varargin{k + 1});
        if numel(text) > 63
            error('ocean_nav:INVALID_ARGUMENT', '%s is longer than 63 characters', varargin{k});
        end
        varargin{k + 1} = int8([double(text), zeros(1, 64 - numel(text))]);
    end
end
options = ocean_nav.set_fields(options, varargin{:});
end
