function message = last_error()
%OCEAN_NAV.LAST_ERROR The calling thread's last error message (ocean_nav_last_error). Failing
%calls raise it already, as the message of an 'ocean_nav:<STATUS>' error.
ocean_nav.init();
message = ocean_nav_mex('last_error');
end
