function options = netcdf_options(varargin)
%OCEAN_NAV.NETCDF_OPTIONS The default NetCDF options (auto-detected convention and variables,
%the surface, the whole file, native resolution, strict time span) with name-value overrides:
%   options = ocean_nav.netcdf_options('south_deg', 44, 'north_deg', 45, 'u_variable', 'u_sur');
%The variable-name fields take text (at most 63 characters), 'grid_file' (a separate CROCO
%grid file with coordinates, angle and masks) text of at most 1023 characters;
%'time_reference_unix_s' is the model's initialisation time (Unix s) for files whose times
%have no reference date (NaN: an artificial epoch, Unix 0; info().times_are_relative is 1).
ocean_nav.load();
out = libstruct('OceanNavNetcdfOptions');
status = calllib('ocean_nav', 'ocean_nav_netcdf_options_default', out);
ocean_nav.check(status, 'ocean_nav_netcdf_options_default');
options = get(out);
names = {'u_variable', 'v_variable', 'time_variable', 'lon_variable', 'lat_variable', 'grid_file'};
capacity = [64, 64, 64, 64, 64, 1024];
for k = 1:2:numel(varargin)
    which = find(strcmp(varargin{k}, names));
    if ~isempty(which) && (ischar(varargin{k + 1}) || isstring(varargin{k + 1}))
        text = char(varargin{k + 1});
        n = capacity(which);
        if numel(text) > n - 1
            error('ocean_nav:INVALID_ARGUMENT', '%s is longer than %d characters', varargin{k}, n - 1);
        end
        varargin{k + 1} = int8([double(text), zeros(1, n - numel(text))]);
    end
end
options = ocean_nav.set_fields(options, varargin{:});
end
