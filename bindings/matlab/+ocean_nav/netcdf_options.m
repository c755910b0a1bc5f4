function options = netcdf_options(varargin)
%OCEAN_NAV.NETCDF_OPTIONS The default NetCDF options (auto-detected convention and variables, the
%surface, the whole file, native resolution, strict time span) with name-value overrides, e.g.
%('south_deg', 44, 'north_deg', 45, 'u_variable', 'u_sur'); variable names are text of at most 63
%characters.
ocean_nav.init();
options = ocean_nav.set_fields(ocean_nav_mex('netcdf_options_default'), varargin{:});
end
